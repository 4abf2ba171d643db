#!/usr/bin/env bash
# The cost model of many studies, measured on this machine:
#   bash scripts/bench-batch.sh [BUILD_DIR]      (default build/release; CLEARVIEW_RENDER=EXE
#                                                 runs another clearview-render)
# One batch of report images (800x600, the default preset) of the bundled samples (the head
# DICOM series, the abdomen NIfTI) and a shared DICOM series, run one job at a time: each job's
# wall and CPU time; the batch's own overhead per job (its wall minus its jobs'); a job's fixed
# cost (a 16^3 volume at 64x48: process start, GL start, programs, PNG), then the same batch with
# as many jobs at once as cores, and, where Slurm and munge are installed and we are root, as a
# job array on a single-node cluster (tests/batch/slurm-cluster.sh). Prints a table, studies per
# hour per core, and the checks with "holds" / "MISSED"; writes BUILD_DIR/bench-batch.json.
set -euo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"
build="$(realpath "${1:-$root/build/release}")"
render="${CLEARVIEW_RENDER:-$build/app/clearview-render}"  # a copy, while others rebuild
[ -x "$render" ] || { echo "bench-batch.sh: no $render (build clearview-render first)" >&2; exit 2; }
command -v jq >/dev/null || { echo "bench-batch.sh: needs jq" >&2; exit 2; }
shared="$root/../shared/data"
cores="$(nproc)"
work="$(mktemp -d "${TMPDIR:-/tmp}/clearview-bench-batch.XXXXXX")"
cluster=""
cleanup() {
    if [ -n "$cluster" ]; then
        cluster_stop "$cluster"
        rm -rf "$cluster"
    fi
    rm -rf "$work"
}
trap cleanup EXIT
export CLEARVIEW_SAMPLES="$root/resources/samples"

# The studies, twice each (a department's list repeats kinds of study, not files).
studies=("$root/resources/samples/head" "$root/resources/samples/abdomen/ct.nii.gz")
[ -d "$shared/ct/philips-phantom-5mm" ] && studies+=("$shared/ct/philips-phantom-5mm")
make_list() {  # make_list DIR
    mkdir -p "$1"
    local i=0 s
    for _ in 1 2; do
        for s in "${studies[@]}"; do
            i=$((i + 1))
            printf '%s\tstudy-%02d.png\n' "$s" "$i"
        done
    done >"$1/list.tsv"
}
batch() {  # batch DIR OPTION...: the summary in DIR/summary.json
    local d="$1"
    shift
    "$render" --batch "$d/list.tsv" "$@" >"$d/summary.json" 2>"$d/progress.log" ||
        { echo "bench-batch.sh: the batch in $d failed:" >&2; tail -n 5 "$d/progress.log" >&2; exit 3; }
}

# Warm-up: the shader programs and Mesa's caches as a second start finds them.
mkdir -p "$work/warm"
printf '%s\twarm.png\n' "${studies[0]}" >"$work/warm/list.tsv"
batch "$work/warm"

make_list "$work/serial"
batch "$work/serial" --batch-parallel 1
make_list "$work/parallel"
batch "$work/parallel" --batch-parallel "$cores"

# The fixed cost of a job: a 16^3 volume at 64x48 pixels, five times.
mkdir -p "$work/tiny"
{
    printf 'NRRD0004\ntype: short\ndimension: 3\nspace: left-posterior-superior\n'
    printf 'sizes: 16 16 16\nspace directions: (1,0,0) (0,1,0) (0,0,1)\nspace origin: (0,0,0)\n'
    printf 'encoding: raw\nendian: little\n\n'
    head -c 8192 /dev/urandom
} >"$work/tiny/tiny.nrrd"
for i in 1 2 3 4 5; do printf 'tiny.nrrd\ttiny-%d.png\n' "$i"; done >"$work/tiny/list.tsv"
batch "$work/tiny" --size 64x48

slurm='null'
# shellcheck source=../tests/batch/slurm-cluster.sh
source "$root/tests/batch/slurm-cluster.sh"
if [ -z "$(cluster_missing)" ]; then
    cluster="$(mktemp -d /tmp/clearview-slurm.XXXXXX)"
    if cluster_start "$cluster" >"$work/cluster.log" 2>&1; then
        make_list "$work/slurm"
        CLEARVIEW_SLURM_POLL=0.25 bash "$root/scripts/slurm-batch.sh" --tasks "$cores" --render "$render" \
            --work "$work/slurm/work" "$work/slurm/list.tsv" >"$work/slurm/summary.json" \
            2>"$work/slurm/progress.log" || true
        identical=true
        for f in "$work/serial"/study-*.png; do
            cmp -s "$f" "$work/slurm/$(basename "$f")" || identical=false
        done
        slurm="$(jq --argjson identical "$identical" \
            '{seconds, tasks, task_seconds, ok, jobs, identical_to_local: $identical,
              overhead_seconds: (.seconds - (.task_seconds | max) | . * 1000 | round / 1000)}' \
            "$work/slurm/summary.json" 2>/dev/null)" || slurm='null'
    else
        echo "bench-batch.sh: the Slurm cluster did not start (no Slurm figures):" >&2
        tail -n 5 "$work/cluster.log" >&2
    fi
else
    echo "bench-batch.sh: no Slurm figures: missing $(cluster_missing | tr '\n' ' ')" >&2
fi

jq -n --slurpfile s "$work/serial/summary.json" --slurpfile p "$work/parallel/summary.json" \
    --slurpfile t "$work/tiny/summary.json" --argjson slurm "$slurm" --argjson cores "$cores" '
  def median: sort | if length % 2 == 1 then .[length / 2 | floor]
                     else (.[length / 2 - 1] + .[length / 2]) / 2 end;
  def r3: . * 1000 | round / 1000;
  ($s[0]) as $s | ($p[0]) as $p | ($t[0]) as $t |
  {
    cores: $cores, size: "800x600", jobs: $s.jobs,
    job_seconds: ([$s.rendered[].seconds] | median | r3),
    job_cpu_seconds: ([$s.rendered[].cpu_seconds] | median | r3),
    serial_seconds: $s.seconds, parallel_seconds: $p.seconds,
    batch_overhead_per_job_seconds: (($s.seconds - ([$s.rendered[].seconds] | add)) / $s.jobs | r3),
    fixed_job_seconds: ([$t.rendered[].seconds] | median | r3),
    fixed_job_cpu_seconds: ([$t.rendered[].cpu_seconds] | median | r3),
    studies_per_hour_per_core_serial: (3600 * $s.jobs / $s.seconds | round),
    studies_per_hour_per_core_by_cpu: (3600 / ([$s.rendered[].cpu_seconds] | median) | round),
    studies_per_hour_per_core_parallel: (3600 * $p.jobs / $p.seconds / $cores | round),
    per_study: ($s.rendered | group_by(.input) | map({
        study: (.[0].input | split("/") | .[-2:] | join("/")), jobs: length,
        seconds: ([.[].seconds] | median | r3), cpu_seconds: ([.[].cpu_seconds] | median | r3)})),
    slurm: $slurm
  }' >"$build/bench-batch.json"

jq -r '
  "Many studies (\(.jobs) jobs, \(.size), \(.cores) cores): one job at a time",
  (.per_study[] | "  \(.study) (\(.jobs) jobs, median)   wall \(.seconds) s   cpu \(.cpu_seconds) s"),
  "  job (median)                     wall \(.job_seconds) s   cpu \(.job_cpu_seconds) s",
  "  fixed cost of a job (16^3, 64x48) wall \(.fixed_job_seconds) s   cpu \(.fixed_job_cpu_seconds) s",
  "  the batch'"'"'s own overhead per job    \(.batch_overhead_per_job_seconds) s",
  "  batch wall: one at a time \(.serial_seconds) s, \(.cores) at once \(.parallel_seconds) s",
  "Studies per hour per core: \(.studies_per_hour_per_core_serial) one at a time, \(.studies_per_hour_per_core_parallel) with \(.cores) at once, \(.studies_per_hour_per_core_by_cpu) by CPU time",
  (if .slurm == null then "Slurm: not measured (see above)" else
   "Slurm array of \(.slurm.tasks) tasks: \(.slurm.seconds) s (tasks \(.slurm.task_seconds | map(tostring) | join(", ")) s; Slurm'"'"'s own \(.slurm.overhead_seconds) s an array) against \(.parallel_seconds) s locally with \(.cores) at once; images identical to local: \(.slurm.identical_to_local)" end),
  "Checks:",
  "  the batch'"'"'s own overhead per job <= 0.05 s: \(if .batch_overhead_per_job_seconds <= 0.05 then "holds" else "MISSED" end) (\(.batch_overhead_per_job_seconds) s)",
  "  a job'"'"'s fixed cost <= 0.5 of a study'"'"'s wall: \(if .fixed_job_seconds <= 0.5 * .job_seconds then "holds" else "MISSED" end) (\(.fixed_job_seconds / .job_seconds * 100 | round) %)",
  (if .slurm == null then empty else
   "  Slurm images byte-identical to local: \(if .slurm.identical_to_local then "holds" else "MISSED" end)" end)
' "$build/bench-batch.json"
echo "wrote $build/bench-batch.json"
