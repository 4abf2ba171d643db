#!/usr/bin/env bash
# The checks CI runs after the test suite (docs/TESTING.md, "CI"), sized for its 2 cores:
#   1. the unit label's test programs (cv_base_tests, cv_unit_tests, cv_store_tests: core,
#      segmentation, io, the study store, render's and the app's logic without GL) built with
#      AddressSanitizer and UBSan, and run with leak checking (tests/sanitizers/lsan.supp names
#      the one leak of a library built without them);
#   2. clang-tidy (.clang-tidy, every finding an error) over the base layers' sources, core/
#      and segmentation/, as the tidy preset compiles them.
# The whole tree goes through tidy with `cmake --preset tidy && cmake --build --preset tidy`, and
# every test under the sanitizers with the asan preset; both take too long for CI's budget
# (docs/TESTING.md, "Sanitizers and tidy").
#   bash scripts/ci-checks.sh
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)

start=$(date +%s)
cmake --preset asan -DCLEARVIEW_BUILD_BENCH=OFF >/dev/null
unit_programs=(cv_base_tests cv_unit_tests cv_store_tests)
cmake --build --preset asan -j "$jobs" --target "${unit_programs[@]}"
for program in "${unit_programs[@]}"; do
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
        LSAN_OPTIONS="suppressions=$PWD/tests/sanitizers/lsan.supp" \
        "build/asan/tests/$program" --gtest_brief=1
done
echo "ci-checks: the unit tests under ASan and UBSan passed ($(($(date +%s) - start)) s)"

start=$(date +%s)
cmake --preset tidy -DCLEARVIEW_BUILD_BENCH=OFF >/dev/null
cmake --build --preset tidy -j "$jobs" --target cv_core cv_seg
echo "ci-checks: clang-tidy found nothing in core/ and segmentation/ ($(($(date +%s) - start)) s)"
