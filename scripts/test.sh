#!/usr/bin/env bash
# Sets up, builds in Release and runs every test; then the same tests under AddressSanitizer and
# UndefinedBehaviorSanitizer. Usage: scripts/test.sh [--no-sanitize]
set -euo pipefail
cd "$(dirname "$0")/.."

sanitize=1
for arg in "$@"; do
  case $arg in
    --no-sanitize) sanitize=0 ;;
    *) echo "usage: scripts/test.sh [--no-sanitize]" >&2; exit 2 ;;
  esac
done

if [[ -z ${H36M_DIR:-} && -d ../shared/data/h36m ]]; then export H36M_DIR=$PWD/../shared/data/h36m; fi

# Chromium for the viewer's browser test (tests/apps/viewer_browser_test.cpp) and Graphviz for the
# test that renders a training step's tape; where they cannot be installed, those tests say so and
# are skipped.
scripts/install-packages.sh chromium graphviz ||
  echo "test.sh: Debian's chromium and graphviz could not be installed; the tests that need them will be skipped" >&2
# The sources as .clang-format lays them out (scripts/format.sh formats them), checked first: it
# takes seconds.
if scripts/install-packages.sh clang-format; then
  scripts/format.sh --check
else
  echo "test.sh: Debian's clang-format could not be installed; the layout is not checked" >&2
fi
scripts/setup.sh build/release -DMWAE_WERROR=ON -DMWAE_HEADER_CHECK=ON
# Label long: the 50 kill trials (minutes), run on their own: ctest -L long (docs/reliability.md).
(cd build/release && ctest --output-on-failure -j "$(nproc)" -LE long)
# The evidence: per op, the worst relative error of the Jet, Jacobian and finite-difference checks.
(cd build/release && ./tests/autodiff/verification --gtest_brief=1 | sed -n '/verification evidence/,$p')

if ((sanitize)); then
  # Warnings are enforced by the Release build above; this pass is for runtime errors, without debug
  # info (the stack traces keep names), and without the benchmarks, which no test runs. The tests
  # compile at -O0 and the libraries and programs at -O1 (CMakeLists.txt): the sanitizers'
  # instrumentation makes the optimizer slow on the tests' templates (tests/nn/gru_test.cpp: 184 s
  # at -O1, 76 s at -O0), and the tests run the libraries' code (a sanitized evaluate: 76 s at -O0,
  # 10 s at -O1).
  scripts/setup.sh build/sanitize -DMWAE_SANITIZE=ON -DMWAE_NATIVE=OFF -DMWAE_BENCH=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O0 -DNDEBUG"
  # One OpenMP thread a test here (ctest already runs one test per core); the Release pass above runs
  # the threaded products, and the tests that need two threads ask for them explicitly. The browser
  # test checks a page the sanitizers cannot see into: the Release pass runs it. So does the demo's
  # test, which checks the options demo builds (its stages are the commands that the sanitized
  # Commands tests run one by one) and took 274 of this pass's 1,063 test-seconds.
  (cd build/sanitize && OMP_NUM_THREADS=1 ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=$PWD/../../scripts/lsan.supp \
     UBSAN_OPTIONS=print_stacktrace=1 \
     ctest --output-on-failure -j "$(nproc)" -LE "browser|long" -E '^Commands\.DemoTrainsTheRecipeAndRunsEveryStage$')
fi
