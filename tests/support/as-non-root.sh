#!/usr/bin/env bash
# Runs the named GoogleTest cases of one test program as the unprivileged user `nobody`, for the
# tests of file permissions: root reads and writes past any permission, so as root (CI runs as
# root) those tests skip under their own names, and this runs them again where they mean something.
#   as-non-root.sh PROGRAM SUITE.NAME[:SUITE.NAME...]
# The cases get a scratch folder of their own (HOME, TMPDIR, the test output folder); the program
# cache is off (the build's is root's). Exit 0 when every case named ran and passed, 1 when one
# failed, skipped anyway or did not run (a renamed test), 77 (CTest: skipped) when not run as root,
# where the cases ran unskipped under their own names already.
set -euo pipefail
program=$1 filter=$2
if [ "$(id -u)" -ne 0 ]; then
    echo "skipped: not root ($(id -un)): the cases ran under their own names already"
    exit 77
fi
user=nobody
group=$(id -gn "$user")
command -v setpriv >/dev/null || { echo "setpriv (util-linux) is not installed" >&2; exit 1; }
work=$(mktemp -d /tmp/cv-as-non-root-XXXXXX)
trap 'rm -rf "$work"' EXIT
chown "$user:$group" "$work"
log="$work/log"
status=0
setpriv --reuid="$user" --regid="$group" --clear-groups \
    env HOME="$work" TMPDIR="$work" XDG_CACHE_HOME="$work/cache" XDG_CONFIG_HOME="$work/config" \
    CLEARVIEW_TEST_OUTPUT="$work/test-output" CLEARVIEW_PROGRAM_CACHE=off \
    "$program" --gtest_filter="$filter" >"$log" 2>&1 || status=$?
cat "$log"
wanted=$(tr ':' '\n' <<<"$filter" | grep -c .)
passed=$(sed -n 's/^\[  PASSED  \] \([0-9]*\) tests\?\..*/\1/p' "$log")
if [ "$status" -ne 0 ]; then
    echo "FAILED as $user: exit $status" >&2
    exit 1
fi
if grep -q '^\[  SKIPPED \]' "$log"; then
    echo "FAILED: a case skipped as $user, which is what this run is for" >&2
    exit 1
fi
if [ "${passed:-0}" -ne "$wanted" ]; then
    echo "FAILED: ${passed:-0} of the $wanted cases named passed as $user" >&2
    exit 1
fi
echo "as $user: $passed case(s) passed"
