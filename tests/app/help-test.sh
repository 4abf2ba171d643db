#!/usr/bin/env bash
# clearview's command line without a display: --help exits 0 with a usage text that names every
# option, --version names the program, an unknown option and an option without its value exit 2
# (usage) with a message. Nothing here opens a window.
#   help-test.sh CLEARVIEW
set -uo pipefail
app=$1
failures=0
fail() { echo "FAILED: $*" >&2; failures=$((failures + 1)); }
out=$(env -u DISPLAY -u WAYLAND_DISPLAY "$app" --help 2>&1)
status=$?
[ "$status" -eq 0 ] || fail "--help exits $status"
grep -q '^Usage: clearview ' <<<"$out" || fail "no usage line: $out"
for opt in --labels --label-names --sample --series --session --screenshot --report-first-frame \
           --help --version 'FOLDER|FILE' 'not for diagnosis'; do
    grep -qF -- "$opt" <<<"$out" || fail "--help does not name $opt"
done
out=$(env -u DISPLAY -u WAYLAND_DISPLAY "$app" --version 2>&1)
[ $? -eq 0 ] && grep -q '^clearview [0-9]' <<<"$out" || fail "--version: $out"
out=$(env -u DISPLAY -u WAYLAND_DISPLAY "$app" --no-such-option 2>&1)
status=$?
[ "$status" -eq 2 ] || fail "an unknown option exits $status"
grep -q "no-such-option" <<<"$out" || fail "the unknown option is not named: $out"
out=$(env -u DISPLAY -u WAYLAND_DISPLAY "$app" --labels 2>&1)
status=$?
[ "$status" -eq 2 ] || fail "--labels without its value exits $status"
grep -q "labels" <<<"$out" || fail "the option without its value is not named: $out"
[ "$failures" -eq 0 ] || exit 1
echo "PASSED: clearview --help, --version and usage errors"
