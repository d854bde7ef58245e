#!/usr/bin/env bash
# The README's test command: install dependencies, configure, build, run the test suite.
#   scripts/test.sh            # everything but the tests labelled `slow`
#   SCAT_TEST_LABELS=slow scripts/test.sh   # only the slow ones (long trainings, soak runs)
#   SCAT_SANITIZE=address,undefined scripts/test.sh   # the suite under ASan + UBSan (build-address-undefined/)
#   SCAT_SANITIZE=thread SCAT_TEST_REGEX="test_server_(engine|grpc|sweep)" scripts/test.sh   # TSan, the server's threads
# Sanitizer runs use their own build folder, and the suppressions in fuzz/lsan.supp and
# tests/tsan.supp, each explained there (docs/hardening.md has the results).
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh

SANITIZE=${SCAT_SANITIZE:-}
if [ -n "$SANITIZE" ]; then
  BUILD_DIR=${BUILD_DIR:-build-${SANITIZE//,/-}}
  # halt_on_error: the first report fails its test; detect_leaks with the explained suppressions.
  export ASAN_OPTIONS=${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=1:detect_stack_use_after_return=0}
  export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/fuzz/lsan.supp:print_suppressions=0}
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
  export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/tests/tsan.supp}
  # OpenCV's camera back ends leak what they allocate when probing hardware (fuzz/lsan.supp).
  export OPENCV_VIDEOIO_PRIORITY_FIREWIRE=0 OPENCV_VIDEOIO_PRIORITY_GPHOTO2=0
fi
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSCAT_SANITIZE="$SANITIZE"
cmake --build "$BUILD_DIR" -j "$JOBS"

select=()
[ -n "${SCAT_TEST_REGEX:-}" ] && select=(-R "$SCAT_TEST_REGEX")
if [ -n "${SCAT_TEST_LABELS:-}" ]; then
  ctest --test-dir "$BUILD_DIR" --output-on-failure -L "$SCAT_TEST_LABELS" "${select[@]}"
else
  ctest --test-dir "$BUILD_DIR" --output-on-failure -LE slow -j "$JOBS" "${select[@]}"
fi
