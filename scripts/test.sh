#!/usr/bin/env bash
# The README's test command: install dependencies, configure, build, run the test suite.
#   scripts/test.sh            # everything but the tests labelled `slow`
#   SCAT_TEST_LABELS=slow scripts/test.sh   # only the slow ones (long trainings, soak runs)
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh

BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build "$BUILD_DIR" -j "$JOBS"

if [ -n "${SCAT_TEST_LABELS:-}" ]; then
  ctest --test-dir "$BUILD_DIR" --output-on-failure -L "$SCAT_TEST_LABELS"
else
  ctest --test-dir "$BUILD_DIR" --output-on-failure -LE slow -j "$JOBS"
fi
