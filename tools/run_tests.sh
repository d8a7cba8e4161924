#!/usr/bin/env bash
# Builds and runs every test: the C++ suite (ctest, including the installed-package consumer and
# the NLopt example) and the Python suite (pytest, against the installed package).
set -euo pipefail
cd "$(dirname "$0")/.."
# The project environment tools/setup.sh made (MISO_VENV as there), as an absolute path: pytest runs
# from tests/python.
VENV=${MISO_VENV:-.venv}
case "$VENV" in /*) ;; *) VENV="$PWD/$VENV" ;; esac
PY="$VENV/bin/python"
BUILD=${BUILD_DIR:-build-tests}
JOBS=${JOBS:-$(nproc)}

cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release -DMISO_BUILD_TESTS=ON -DMISO_BUILD_EXAMPLES=ON \
  -DMISO_BUILD_PYTHON=OFF
cmake --build "$BUILD" -j "$JOBS"
ctest --test-dir "$BUILD" --output-on-failure -j "$JOBS"

# The headers of L-SHADE, jSO, CMA-ES, the NLopt globals, ask/tell and the external method under
# AddressSanitizer and UndefinedBehaviorSanitizer (CMakePresets.json's "asan" preset, build-asan/): a
# subset of the C++ tests, built and run instrumented. test_limits runs each of those methods (sizes,
# refusals, ask/tell at the budget), test_external the external method. The cost is the instrumented
# compilation (a few CPU-minutes per test file; test_ask_tell, every algorithm, is the slowest), so
# the default is these two. MISO_ASAN_TESTS names the test targets (space-separated); "none" skips it.
ASAN_TESTS=${MISO_ASAN_TESTS:-test_limits test_external}
if [ "$ASAN_TESTS" != "none" ]; then
  cmake --preset asan -DMISO_BUILD_EXAMPLES=OFF >/dev/null
  # shellcheck disable=SC2086  # one target per word
  cmake --build --preset asan -j "$JOBS" --target $ASAN_TESTS
  # --no-tests=error: a subset naming no test fails instead of passing on nothing.
  ctest --preset asan -j "$JOBS" --no-tests=error -R "^($(echo $ASAN_TESTS | tr ' ' '|'))\$"
fi

# Run from a scratch directory so that the installed package, not the source tree, is imported.
# The statistical cross-validations against pycma, minionpy and mealpy (marked slow) take longer
# than the default run may: MISO_SLOW_TESTS=1 runs them too.
# (pyproject.toml selects -m "not slow"; a second -m replaces it.)
SELECT=()
if [ "${MISO_SLOW_TESTS:-0}" = "1" ]; then SELECT=(-m ""); fi
cd tests/python
$PY -m pytest -q -p no:cacheprovider --rootdir=. -c ../../pyproject.toml "${SELECT[@]}" .

# The reference site, warnings as errors (tools/build_docs.sh).
cd ../..
bash tools/build_docs.sh
