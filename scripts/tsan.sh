#!/usr/bin/env bash
# ThreadSanitizer run of the loading tests (tests/threads): two studies loading at once, a load
# cancelled from another thread, segments prepared in parallel; the Segment Editor's rules on two
# threads. Prints TSan's reports, if any, and
# exits non-zero on a data race.   bash scripts/tsan.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset tsan >/dev/null
cmake --build --preset tsan
# Races inside libraries built without TSan (ITK's thread pool, GDCM) cannot be judged from their
# uninstrumented code: tests/threads/tsan.supp names them; our own code is never suppressed.
TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$PWD/tests/threads/tsan.supp" \
    build/tsan/tests/cv_thread_tests
# The Segment Editor's rules on two threads, every loop split (tests/unit/SegmentEditingTest.cpp).
TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" \
    build/tsan/tests/cv_base_tests --gtest_filter='Threads/SegmentEditing.*/1'
echo "tsan: no data race in the loading tests and the Segment Editor's rules"
