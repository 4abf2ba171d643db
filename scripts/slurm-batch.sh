#!/usr/bin/env bash
# Submits `clearview-render --batch LIST.tsv` as a Slurm job array, waits for it and gathers the
# tasks' summaries into one, in the form of a single batch's (docs/CLI.md, Many studies):
#
#   scripts/slurm-batch.sh [--tasks N] [--render EXE] [--work DIR] LIST.tsv [SBATCH_ARG...]
#                          [-- RENDER_OPTION...]
#
# Task K of N renders every N-th job of the list from the K-th (`--batch-part slurm`); the list,
# its studies, the outputs and the work folder must be on a file system every node sees. Tasks
# skip jobs whose outputs exist, so submitting the same list again finishes what is left.
# CLEARVIEW_SLURM_POLL: seconds between two looks at the queue while waiting (default 2).
#   --tasks N     array tasks (default: the number of jobs, at most 100)
#   --render EXE  clearview-render (default: $CLEARVIEW_RENDER, else build/release's, else PATH)
#   --work DIR    the tasks' summaries (part-K.json), logs (part-K.log) and summary.json
#                 (default: a new folder .clearview-slurm-JOBID... beside the list)
# SBATCH_ARGs go to sbatch (e.g. --partition=x --time=2:00:00 --mem=4G); RENDER_OPTIONs to every
# job (e.g. --size 1024x768 --view left). Prints the summary on stdout (and writes it to
# DIR/summary.json): {list, jobs, ok, skipped, failed: [{line, input, error}], rendered, seconds,
# cpu_seconds, tasks, slurm_job, work}; a task that ended without a summary fails each of its jobs
# with its log's last line. Exit 0 when every job succeeded, 3 when any failed, 2 for bad usage.
set -euo pipefail

usage() {
    sed -n '4,5p' "$0" | sed 's/^# *//' >&2
    exit 2
}

tasks="" render="${CLEARVIEW_RENDER:-}" work=""
while [ $# -gt 0 ]; do
    case "$1" in
    --tasks) tasks="${2:?--tasks needs a number}"; shift 2 ;;
    --render) render="${2:?--render needs a path}"; shift 2 ;;
    --work) work="${2:?--work needs a folder}"; shift 2 ;;
    -h | --help) usage ;;
    *) break ;;
    esac
done
[ $# -ge 1 ] || usage
list="$1"
shift
sbatch_args=() render_args=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do
    sbatch_args+=("$1")
    shift
done
[ $# -gt 0 ] && shift
render_args=("$@")

command -v jq >/dev/null || { echo "slurm-batch.sh: needs jq (apt-get install jq)" >&2; exit 2; }
command -v sbatch >/dev/null || { echo "slurm-batch.sh: needs sbatch (slurm-wlm)" >&2; exit 2; }
[ -f "$list" ] && [ -r "$list" ] || { echo "slurm-batch.sh: $list: no such batch list file" >&2; exit 3; }
list="$(realpath "$list")"
if [ -z "$render" ]; then
    here="$(cd "$(dirname "$0")/.." && pwd)"
    if [ -x "$here/build/release/app/clearview-render" ]; then
        render="$here/build/release/app/clearview-render"
    else
        render="$(command -v clearview-render || true)"
    fi
fi
[ -n "$render" ] && [ -x "$render" ] || { echo "slurm-batch.sh: clearview-render not found (--render EXE)" >&2; exit 2; }
render="$(realpath "$render")"

# The jobs of the list, as clearview-render counts them (blank lines and '#' lines are none).
jobs_of_list() { awk -F'\t' '!/^[ \t]*\r?$/ && !/^#/ { print NR }' "$list"; }
njobs="$(jobs_of_list | wc -l)"
[ "$njobs" -gt 0 ] || { echo "slurm-batch.sh: $list holds no jobs" >&2; exit 3; }
if [ -z "$tasks" ]; then
    tasks=$((njobs < 100 ? njobs : 100))
fi
[[ "$tasks" =~ ^[1-9][0-9]*$ ]] || { echo "slurm-batch.sh: --tasks: a whole number from 1" >&2; exit 2; }
[ "$tasks" -le "$njobs" ] || tasks="$njobs"

if [ -z "$work" ]; then
    work="$(mktemp -d "$(dirname "$list")/.clearview-slurm-XXXXXX")"
else
    mkdir -p "$work"
fi
work="$(realpath "$work")"
rm -f "$work"/part-*.json "$work"/part-*.log "$work/summary.json"

# The task: this part of the list, its summary on stdout (part-K.json), progress on stderr.
{
    echo '#!/usr/bin/env bash'
    printf 'exec %q --batch %q --batch-part slurm' "$render" "$list"
    for a in "${render_args[@]}"; do printf ' %q' "$a"; done
    echo
} >"$work/task.sh"
chmod +x "$work/task.sh"

start="$(date +%s.%N)"
jobid="$(sbatch --parsable --array="1-$tasks" --job-name=clearview-batch \
    --output="$work/part-%a.json" --error="$work/part-%a.log" "${sbatch_args[@]}" "$work/task.sh")" ||
    { echo "slurm-batch.sh: sbatch did not submit the array" >&2; exit 3; }
jobid="${jobid%%;*}"
echo "slurm-batch.sh: job $jobid, $tasks tasks, $njobs jobs; work folder $work" >&2
# Waiting: squeue every $poll s until no task is left (sbatch --wait checks ever more rarely, up
# to every 10 s, which adds as much to a short batch). A controller that stops answering for
# 2 minutes ends the wait; the tasks without a summary are then reported as failed.
poll="${CLEARVIEW_SLURM_POLL:-2}"
misses=0
while :; do
    if left="$(squeue -h -j "$jobid" -o %i 2>"$work/squeue.err")"; then
        [ -n "$left" ] || break
        misses=0
    elif grep -q "Invalid job id" "$work/squeue.err"; then
        break  # finished and already purged by the controller
    else
        misses=$((misses + 1))
        if [ $((misses * ${poll%.*})) -ge 120 ] || [ "$misses" -ge 240 ]; then
            echo "slurm-batch.sh: the Slurm controller stopped answering: $(cat "$work/squeue.err")" >&2
            break
        fi
    fi
    sleep "$poll"
done
end="$(date +%s.%N)"

# Gather: each task's summary, or for a task without one, its jobs failed with its log's last line.
parts=()
for ((k = 1; k <= tasks; k++)); do
    f="$work/part-$k.json"
    if jq -e 'has("jobs") and has("failed")' "$f" >/dev/null 2>&1; then
        parts+=("$f")
        continue
    fi
    why="$(grep -v '^\s*$' "$work/part-$k.log" 2>/dev/null | tail -n 1 || true)"
    why="array task $k of job $jobid gave no summary${why:+: $why}"
    jobs_of_list | awk -v k="$k" -v n="$tasks" '(NR - 1) % n == k - 1' |
        while read -r line; do
            input="$(sed -n "${line}p" "$list" | cut -f1)"
            jq -n --argjson line "$line" --arg input "$input" --arg error "$why" \
                '{line: $line, input: $input, error: $error}'
        done | jq -s --argjson k "$k" --arg n "$tasks" --arg list "$list" \
        '{list: $list, part: "\($k)/\($n)", jobs: length, ok: 0, skipped: 0, failed: ., rendered: [],
          seconds: 0, cpu_seconds: 0}' >"$work/part-$k.missing.json"
    parts+=("$work/part-$k.missing.json")
done
jq -s --arg seconds "$(awk -v a="$start" -v b="$end" 'BEGIN { print b - a }')" --argjson tasks "$tasks" --arg job "$jobid" \
    --arg work "$work" '{
      list: .[0].list,
      jobs: (map(.jobs) | add), ok: (map(.ok) | add), skipped: (map(.skipped) | add),
      failed: (map(.failed) | add | sort_by(.line)),
      rendered: (map(.rendered) | add | sort_by(.line)),
      seconds: ($seconds | tonumber), cpu_seconds: (map(.cpu_seconds) | add * 1000 | round / 1000),
      tasks: $tasks, task_seconds: map(.seconds), slurm_job: $job, work: $work}' "${parts[@]}" |
    tee "$work/summary.json"
[ "$(jq '.failed | length' "$work/summary.json")" -eq 0 ] || exit 3
