#!/usr/bin/env bash
# The whole test suite: set-up and build (scripts/setup.sh), then every test with ctest
# (the Python module's pytest included), then the configuration a user who only links
# slds::slds gets (build-lib/: no tests, experiments or benchmarks; the shared library) is
# configured, so that its CMake logic is checked too. Its sources are the library's,
# compiled above with the same flags and checked installed by tests/consumer and, linked
# as a shared library, by ctest's shared_library_runs_the_quickstart; compiling them a
# second time cost 4 of the 20 minutes CI may take.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
echo "== running the test suite (ctest)"
ctest --test-dir build --output-on-failure -j "$(nproc)" --timeout 900
echo "== configuring the shared library alone (build-lib/: BUILD_SHARED_LIBS=ON; no tests,"
echo "   experiments, benchmarks; ctest's shared_library_runs_the_quickstart links and runs it)"
cmake -S . -B build-lib -DCMAKE_BUILD_TYPE=Release -DBUILD_SHARED_LIBS=ON -DSLDS_BUILD_TESTS=OFF \
  -DSLDS_BUILD_EXPERIMENTS=OFF -DSLDS_BUILD_BENCHMARKS=OFF >> build.log 2>&1 ||
  { tail -n 60 build.log; exit 1; }
echo "== library-only configuration done"
