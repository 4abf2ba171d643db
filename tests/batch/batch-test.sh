#!/usr/bin/env bash
# clearview-render --batch as a department runs it (docs/CLI.md, "Many studies"):
#   batch-test.sh local  RENDER SOURCE_DIR SHARED_DATA WORK   continue-on-error, a crash and a hang
#                                                             of one job, bad lists, usage, parts
#   batch-test.sh resume ...   a batch killed part-way and started again finishes what is left
#   batch-test.sh slurm  ...   the same list locally and as a Slurm job array on a single-node
#                              cluster started here (tests/batch/slurm-cluster.sh): the same PNGs
# Exit 0 when every check held, 1 otherwise, 77 (skipped, with the reason) only where munge or
# Slurm cannot run here at all, or the shared data is absent.
set -uo pipefail

mode="$1" render="$2" src="$3" shared="$4" work="$5"
here="$(cd "$(dirname "$0")" && pwd)"
render="$(realpath "$render")"
size=200x150
failures=0
fail() {
    echo "FAILED: $*" >&2
    failures=$((failures + 1))
}
expect() {  # expect DESCRIPTION COMMAND...: the command must succeed
    local what="$1"
    shift
    "$@" || fail "$what"
}
field() { jq -r "$1" "$2" 2>/dev/null; }
no_temporaries() { ! find "$1" -name '.clearview-tmp-*' | grep -q .; }
png_size() { identify -format '%wx%h' "$1" 2>/dev/null; }
finish() {
    if [ "$failures" -eq 0 ]; then
        echo "PASSED: batch $mode"
        exit 0
    fi
    echo "$failures check(s) failed (batch $mode); files in $work" >&2
    exit 1
}

rm -rf "$work"
mkdir -p "$work"
# Without the shared data (docs/TESTING.md, "Data") the batch is not run: skipped, saying why.
if [ ! -f "$shared/SOURCES.md" ]; then
    echo "skipped: the shared data is absent ($shared/SOURCES.md not found)"
    exit 77
fi
# A session of its own for one job: another view and size, which override the command line's.
"$render" --sample head --view left --size 160x120 --out "$work/session.png" \
    --save-session "$work/left.json" 2>/dev/null || { echo "cannot make the session" >&2; exit 1; }

# The list: a comment, a DICOM folder and a volume file of the samples (relative to the list's
# folder, through a link), a shared DICOM series, a study that does not exist, a job with a session.
make_list() {
    local d="$1"
    mkdir -p "$d"
    ln -sfn "$src/resources/samples" "$d/samples"
    {
        echo "# input	output	session"
        printf '%s\t%s\n' samples/head head.png samples/abdomen/ct.nii.gz abdomen.png \
            "$shared/ct/philips-phantom-5mm" phantom.png /no/such/study missing.png
        printf '%s\t%s\t%s\n' samples/head head-left.png "$work/left.json"
    } >"$d/list.tsv"
}
outputs=(head.png abdomen.png phantom.png head-left.png)

# Checks the summary of the list above: 5 jobs, the study that does not exist (line 5) failed.
check_summary() {
    local json="$1" what="$2"
    expect "$what: 5 jobs" [ "$(field .jobs "$json")" = 5 ]
    expect "$what: 4 ok" [ "$(field .ok "$json")" = 4 ]
    expect "$what: one failed, line 5" [ "$(field '[.failed[].line] | tostring' "$json")" = "[5]" ]
    expect "$what: the error names the study" \
        grep -q /no/such/study <<<"$(field '.failed[0].error' "$json")"
}

run_batch() {  # run_batch DIR [OPTION...]: the batch from another folder; rc in $rc
    local d="$1"
    shift
    (cd / && "$render" --batch "$d/list.tsv" "$@" >"$d/summary.json" 2>"$d/progress.log")
    rc=$?
}

if [ "$mode" = local ]; then
    d="$work/list"
    make_list "$d"
    run_batch "$d" --size "$size" --batch-parallel 2
    expect "a failed job makes exit 3 (got $rc)" [ "$rc" = 3 ]
    check_summary "$d/summary.json" "first run"
    for o in "${outputs[@]}"; do expect "$o written" [ -s "$d/$o" ]; done
    expect "no missing.png" [ ! -e "$d/missing.png" ]
    expect "--size applies to every job" [ "$(png_size "$d/head.png")" = "$size" ]
    expect "--size applies to the volume file's job" [ "$(png_size "$d/abdomen.png")" = "$size" ]
    expect "the session's size overrides the command line's" \
        [ "$(png_size "$d/head-left.png")" = 160x120 ]
    expect "the session's job is the session's image" cmp -s "$d/head-left.png" "$work/session.png"
    expect "no temporaries left" no_temporaries "$d"

    # Started again: every finished job is skipped, the failed one tried again.
    run_batch "$d" --size "$size"
    expect "rerun: exit 3 (got $rc)" [ "$rc" = 3 ]
    check_summary "$d/summary.json" "rerun"
    expect "rerun: 4 skipped" [ "$(field .skipped "$d/summary.json")" = 4 ]
    expect "rerun: nothing rendered" [ "$(field '.rendered | length' "$d/summary.json")" = 0 ]

    # Parts of a job array: part 1/2 has lines 2, 4, 6; part 2/2 lines 3 and 5 (5 fails).
    run_batch "$d" --size "$size" --batch-part 1/2
    expect "part 1/2: exit 0 (got $rc)" [ "$rc" = 0 ]
    expect "part 1/2: 3 jobs" [ "$(field '"\(.jobs) \(.skipped) \(.part)"' "$d/summary.json")" = "3 3 1/2" ]
    run_batch "$d" --size "$size" --batch-part 2/2
    expect "part 2/2: exit 3 (got $rc)" [ "$rc" = 3 ]
    expect "part 2/2: 2 jobs, line 5 failed" \
        [ "$(field '"\(.jobs) \(.skipped) \([.failed[].line])"' "$d/summary.json")" = "2 1 [5]" ]

    # A job that crashes (SIGSEGV) or hangs (past --job-timeout) fails alone; the rest go on.
    c="$work/crash"
    mkdir -p "$c"
    printf '%s\t%s\n' "$src/resources/samples/head" crash.png \
        "$src/resources/samples/abdomen/ct.nii.gz" after.png >"$c/list.tsv"
    "$render" --batch "$c/list.tsv" --size "$size" >"$c/summary.json" 2>"$c/progress.log" &
    batch=$!
    child=""
    for ((i = 0; i < 200; i++)); do
        child="$(pgrep -P "$batch" | head -n 1)"
        [ -z "$child" ] || break
        sleep 0.05
    done
    if [ -n "$child" ]; then
        sleep 0.3
        kill -SEGV "$child"
    else
        fail "the batch started no job process"
    fi
    wait "$batch"
    rc=$?
    expect "crash: exit 3 (got $rc)" [ "$rc" = 3 ]
    expect "crash: line 1 failed on signal 11" \
        grep -q "signal 11" <<<"$(field '.failed[] | select(.line == 1) | .error' "$c/summary.json")"
    expect "crash: the next job was rendered" [ "$(field .ok "$c/summary.json")" = 1 ]
    expect "crash: after.png written" [ -s "$c/after.png" ]
    expect "crash: no crash.png" [ ! -e "$c/crash.png" ]
    expect "crash: no temporaries left" no_temporaries "$c"
    rm -f "$c/after.png"
    (cd / && "$render" --batch "$c/list.tsv" --size "$size" --job-timeout 0.2 \
        >"$c/summary.json" 2>"$c/progress.log")
    rc=$?
    expect "hang: exit 3 (got $rc)" [ "$rc" = 3 ]
    expect "hang: both jobs stopped at the time limit" \
        [ "$(field '[.failed[] | select(.error | test("--job-timeout"))] | length' "$c/summary.json")" = 2 ]
    expect "hang: no partial outputs" [ ! -e "$c/crash.png" -a ! -e "$c/after.png" ]
    expect "hang: no temporaries left" no_temporaries "$c"

    # Bad lists: exit 3 with the file and line named, before any job runs.
    b="$work/bad"
    mkdir -p "$b"
    bad_list() {  # bad_list NAME EXPECTED_MESSAGE_PART CONTENT [OPTION...]
        printf '%b' "$3" >"$b/$1.tsv"
        local err name="$1" says="$2"
        shift 3
        err="$(cd / && "$render" --batch "$b/$name.tsv" --size "$size" "$@" 2>&1 >/dev/null)"
        local r=$?
        expect "$name: exit 3 (got $r: $err)" [ "$r" = 3 ]
        expect "$name: the message names the file ($err)" grep -qF "$b/$name.tsv" <<<"$err"
        expect "$name: the message says \"$says\" ($err)" grep -qF -- "$says" <<<"$err"
    }
    head="$src/resources/samples/head"
    bad_list empty "holds no jobs" ""
    err="$("$render" --batch "$b/missing-file.tsv" 2>&1)"
    expect "a missing list: exit 3 and named" grep -qF "$b/missing-file.tsv: no such" <<<"$err"
    bad_list columns "line 2: expected INPUT<TAB>OUT.png" "$head\tok.png\n$head ok2.png\n"
    bad_list empty-column "line 1: column 2 is empty" "$head\t\n"
    bad_list duplicate "line 3: the output $b/same.png is also the output of line 1" \
        "$head\tsame.png\n\n$head\t./same.png\n"
    bad_list same-as-input "line 2: the output $b/x.nii.gz is the input of line 1" \
        "x.nii.gz\ty.png\n$head\tx.nii.gz\n"
    bad_list into-dicom "lies inside the DICOM folder" "$head\t$head/out.png\n"
    bad_list no-jobs "holds no jobs" "# nothing\n\n"
    expect "bad lists: nothing rendered" [ ! -e "$b/ok.png" -a ! -e "$b/same.png" ]
    # Outputs that are devices or folders are refused when the list is read, --force or not;
    # the list and the inputs are never outputs, even with --force (by path, link or hard link).
    bad_list full-device "line 1: the output /dev/full is a device" "$head\t/dev/full\n"
    bad_list null-device "line 2: the output /dev/null is a device" \
        "$head\tok.png\n$head\t/dev/null\n" --force
    mkdir -p "$b/existing-folder"
    bad_list folder-output "line 1: the output $b/existing-folder is a folder" \
        "$head\texisting-folder\n" --force
    bad_list list-itself "line 1: the output $b/list-itself.tsv is the batch list itself" \
        "$head\tlist-itself.tsv\n" --force
    expect "the list is left as it was" grep -qF "list-itself.tsv" "$b/list-itself.tsv"
    echo "not a volume" >"$b/input.nii.gz"
    ln -f "$b/input.nii.gz" "$b/hard-link.png"
    ln -sf input.nii.gz "$b/sym-link.png"
    bad_list input-hard-link "line 1: the output $b/hard-link.png is the input of this line" \
        "input.nii.gz\thard-link.png\n" --force
    bad_list input-sym-link "line 2: the output $b/sym-link.png is the input of line 1" \
        "input.nii.gz\tok.png\n$head\tsym-link.png\n" --force
    bad_list same-as-input-forced "line 2: the output $b/x.nii.gz is the input of line 1" \
        "x.nii.gz\ty.png\n$head\tx.nii.gz\n" --force
    expect "the input is left as it was" grep -qx "not a volume" "$b/input.nii.gz"
    expect "bad lists: nothing rendered, even with --force" [ ! -e "$b/ok.png" ]
    mkfifo "$b/fifo.tsv"
    err="$(timeout 10 "$render" --batch "$b/fifo.tsv" 2>&1)"
    expect "a pipe as the list: exit 3, not waited on ($err)" grep -qF "not a regular file" <<<"$err"

    # A line whose path cannot be checked (a name too long, a loop of symbolic links) fails
    # alone, its reason in the summary; the lines after it run.
    h="$work/hostile"
    mkdir -p "$h"
    long="$(printf 'n%.0s' {1..300})"
    ln -sfn loop-b "$h/loop-a"
    ln -sfn loop-a "$h/loop-b"
    printf '%s\t%s\n' "$head" ok1.png "$h/$long/ct.nii.gz" long-input.png "$head" "$long.png" \
        "$h/loop-a" loop-input.png "$head" loop-a/out.png "$head" ok2.png >"$h/list.tsv"
    (cd / && "$render" --batch "$h/list.tsv" --size "$size" >"$h/summary.json" 2>"$h/progress.log")
    rc=$?
    expect "uncheckable paths: exit 3 (got $rc: $(tail -n 2 "$h/progress.log"))" [ "$rc" = 3 ]
    expect "uncheckable paths: 6 jobs, 2 ok" [ "$(field '"\(.jobs) \(.ok)"' "$h/summary.json")" = "6 2" ]
    expect "uncheckable paths: lines 2 to 5 failed" \
        [ "$(field '[.failed[].line] | tostring' "$h/summary.json")" = "[2,3,4,5]" ]
    for n in 2 3; do
        expect "line $n: the reason is the name's length" \
            grep -q "File name too long" <<<"$(field ".failed[] | select(.line == $n) | .error" "$h/summary.json")"
    done
    for n in 4 5; do
        expect "line $n: the reason is the loop" \
            grep -q "symbolic links" <<<"$(field ".failed[] | select(.line == $n) | .error" "$h/summary.json")"
    done
    expect "uncheckable paths: the other lines rendered" [ -s "$h/ok1.png" -a -s "$h/ok2.png" ]
    # A folder one may not search (as root, permissions keep nobody out: then as user nobody).
    p="$work/permission"
    mkdir -p "$p/locked/inside"
    chmod 777 "$p"
    printf '%s\t%s\n' "$p/locked/inside" locked-input.png "$head" locked/out.png "$head" ok.png \
        >"$p/list.tsv"
    chmod 000 "$p/locked"
    as_user=()
    [ "$(id -u)" != 0 ] || as_user=(setpriv --reuid=65534 --regid=65534 --clear-groups)
    (cd / && HOME="$p" XDG_CACHE_HOME="$p/cache" "${as_user[@]}" "$render" --batch "$p/list.tsv" \
        --size "$size" >"$p/summary.json" 2>"$p/progress.log")
    rc=$?
    chmod 755 "$p/locked"
    expect "no permission: exit 3 (got $rc: $(tail -n 2 "$p/progress.log"))" [ "$rc" = 3 ]
    expect "no permission: lines 1 and 2 failed" \
        [ "$(field '[.failed[].line] | tostring' "$p/summary.json")" = "[1,2]" ]
    expect "no permission: the reason is given" \
        grep -q "Permission denied" <<<"$(field '.failed[0].error' "$p/summary.json")"
    expect "no permission: the last line rendered" [ -s "$p/ok.png" ]

    # Options that name one study or one output are usage errors with --batch.
    for opt in "--out x.png" "--info" "--dicom $head" "--timing" "--save-session s.json" \
        "--batch-part 0/2" "--batch-part 3/2" "--job-timeout -1" "--size huge"; do
        # shellcheck disable=SC2086
        "$render" --batch "$d/list.tsv" $opt >/dev/null 2>"$b/usage.err"
        r=$?
        expect "--batch with $opt: exit 2 (got $r: $(cat "$b/usage.err"))" [ "$r" = 2 ]
    done
    finish
fi

if [ "$mode" = resume ]; then
    # Four jobs; the batch is killed outright (SIGKILL) once the first image is there.
    d="$work/list"
    mkdir -p "$d"
    for o in a c; do printf '%s\t%s.png\n' "$src/resources/samples/head" "$o"; done >"$d/list.tsv"
    for o in b d; do printf '%s\t%s.png\n' "$src/resources/samples/abdomen/ct.nii.gz" "$o"; done \
        >>"$d/list.tsv"
    start_and_stop() {  # start_and_stop SIGNAL: the batch, stopped once a.png exists; rc in $rc
        "$render" --batch "$d/list.tsv" --size "$size" >"$d/summary.json" 2>"$d/progress.log" &
        local batch=$! i child=""
        for ((i = 0; i < 1200; i++)); do
            [ ! -e "$d/a.png" ] || break
            sleep 0.05
        done
        child="$(pgrep -P "$batch" | head -n 1)"
        kill "-$1" "$batch"
        wait "$batch"
        rc=$?
        # The job under way ends with its batch (it was told to at its start).
        for ((i = 0; i < 200; i++)); do
            [ -n "$child" ] && [ -e "/proc/$child" ] || break
            sleep 0.05
        done
        expect "$1: the running job ended with the batch" [ -z "$child" -o ! -e "/proc/$child" ]
    }
    start_and_stop KILL
    expect "killed: a.png was there" [ -s "$d/a.png" ]
    done_before=0
    for o in a b c d; do
        if [ -e "$d/$o.png" ]; then
            done_before=$((done_before + 1))
            expect "killed: $o.png is a whole image" [ "$(png_size "$d/$o.png")" = "$size" ]
        fi
    done
    expect "killed part-way (not all four done: $done_before)" [ "$done_before" -lt 4 ]
    expect "killed: no temporaries left" no_temporaries "$d"
    (cd / && "$render" --batch "$d/list.tsv" --size "$size" >"$d/summary.json" 2>"$d/progress.log")
    rc=$?
    expect "resumed: exit 0 (got $rc)" [ "$rc" = 0 ]
    expect "resumed: 4 jobs, 4 ok" [ "$(field '"\(.jobs) \(.ok)"' "$d/summary.json")" = "4 4" ]
    expect "resumed: the $done_before finished jobs skipped" \
        [ "$(field .skipped "$d/summary.json")" = "$done_before" ]
    expect "resumed: the rest rendered" \
        [ "$(field '.rendered | length' "$d/summary.json")" = $((4 - done_before)) ]
    expect "resumed: a.png and c.png (one study) identical" cmp -s "$d/a.png" "$d/c.png"
    expect "resumed: b.png and d.png (one study) identical" cmp -s "$d/b.png" "$d/d.png"

    # The summary says what is on disk: a line is rendered exactly when its image is there.
    on_disk_is_rendered() {  # on_disk_is_rendered WHAT DIR LETTERS...
        local what="$1" dir="$2" n=0 o
        shift 2
        for o in "$@"; do
            n=$((n + 1))
            local rendered failed
            rendered="$(field "[.rendered[] | select(.line == $n)] | length" "$dir/summary.json")"
            failed="$(field "[.failed[] | select(.line == $n)] | length" "$dir/summary.json")"
            if [ -e "$dir/$o.png" ]; then
                expect "$what: $o.png is there, and line $n rendered (not failed: $failed)" \
                    [ "$rendered" = 1 -a "$failed" = 0 ]
            else
                expect "$what: no $o.png, and line $n not rendered" [ "$rendered" = 0 ]
            fi
        done
    }

    # SIGTERM (Ctrl-C, scancel): the batch stops its job and prints what it did.
    rm -f "$d"/[abcd].png
    start_and_stop TERM
    expect "terminated: the batch ended by SIGTERM (got $rc)" [ "$rc" = 143 ]
    expect "terminated: summary says interrupted" [ "$(field .interrupted "$d/summary.json")" = true ]
    expect "terminated: not every job run" [ "$(field .not_run "$d/summary.json")" -ge 1 ]
    expect "terminated: no temporaries left" no_temporaries "$d"
    on_disk_is_rendered terminated "$d" a c b d

    # SIGTERM the moment a job's image appears: the job may still be running (ending its
    # renderer), and is stopped with the batch; its image is there, so it is rendered.
    t="$work/term"
    mkdir -p "$t"
    printf '%s\t%s\n' "$src/resources/samples/head" a.png "$src/resources/samples/head" b.png \
        >"$t/list.tsv"
    stopped_after=0
    for round in 1 2 3; do
        rm -f "$t"/[ab].png
        "$render" --batch "$t/list.tsv" --size "$size" >"$t/summary.json" 2>"$t/progress.log" &
        batch=$!
        for ((i = 0; i < 12000; i++)); do
            [ ! -e "$t/a.png" ] || break
            sleep 0.005
        done
        kill -TERM "$batch"
        wait "$batch"
        ! grep -q "line 1: wrote .*stopped after" "$t/progress.log" ||
            stopped_after=$((stopped_after + 1))
        on_disk_is_rendered "SIGTERM as the image appears (round $round)" "$t" a b
    done
    echo "SIGTERM as the image appeared: $stopped_after of 3 rounds stopped the job after its image"
    finish
fi

if [ "$mode" = slurm ]; then
    # shellcheck source=slurm-cluster.sh
    source "$here/slurm-cluster.sh"
    missing="$(cluster_missing)"
    if [ -n "$missing" ]; then
        echo "SKIPPED: a Slurm cluster cannot run here, missing: $(echo "$missing" | tr '\n' ' ')" \
            "(apt-get install slurm-wlm munge; run as root)"
        exit 77
    fi
    cluster="$(mktemp -d /tmp/clearview-slurm.XXXXXX)"
    trap 'cluster_stop "$cluster"; rm -rf "$cluster"' EXIT
    if ! cluster_start "$cluster"; then
        fail "the single-node Slurm cluster did not start"
        finish
    fi
    make_list "$work/local"
    make_list "$work/slurm"
    t0="$(date +%s.%N)"
    run_batch "$work/local" --size "$size"
    t1="$(date +%s.%N)"
    expect "local: exit 3 (got $rc)" [ "$rc" = 3 ]
    check_summary "$work/local/summary.json" "local"
    CLEARVIEW_SLURM_POLL=0.25 bash "$src/scripts/slurm-batch.sh" --tasks 2 --render "$render" --work "$work/slurm/work" \
        "$work/slurm/list.tsv" --time=10 -- --size "$size" >"$work/slurm/summary.json" \
        2>"$work/slurm/progress.log"
    rc=$?
    t2="$(date +%s.%N)"
    expect "slurm: exit 3 (got $rc; $(tail -n 3 "$work/slurm/progress.log"))" [ "$rc" = 3 ]
    check_summary "$work/slurm/summary.json" "slurm"
    expect "slurm: two array tasks" [ "$(field .tasks "$work/slurm/summary.json")" = 2 ]
    for o in "${outputs[@]}"; do
        expect "slurm: $o is byte-identical to the local one" cmp "$work/local/$o" "$work/slurm/$o"
    done
    awk -v a="$t0" -v b="$t1" -v c="$t2" 'BEGIN {
        printf "5 jobs (4 images at 200x150): local %.1f s, Slurm array of 2 tasks %.1f s\n",
               b - a, c - b }'
    finish
fi

echo "batch-test.sh: unknown mode $mode (local, resume or slurm)" >&2
exit 2
