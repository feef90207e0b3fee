#!/usr/bin/env bash
# The whole test suite: set-up and build (scripts/setup.sh), then every test with ctest,
# then the configuration a user who only links slds::slds gets (build-lib/: no tests,
# experiments or benchmarks) is configured, so that its CMake logic is checked too. Its
# sources are the library's, compiled above with the same flags and checked installed by
# tests/consumer; compiling them a second time cost 4 of the 20 minutes CI may take.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
echo "== running the test suite (ctest)"
ctest --test-dir build --output-on-failure -j "$(nproc)" --timeout 900
echo "== configuring the library alone (build-lib/: no tests, experiments, benchmarks)"
cmake -S . -B build-lib -DCMAKE_BUILD_TYPE=Release -DSLDS_BUILD_TESTS=OFF \
  -DSLDS_BUILD_EXPERIMENTS=OFF -DSLDS_BUILD_BENCHMARKS=OFF >> build.log 2>&1 ||
  { tail -n 60 build.log; exit 1; }
echo "== library-only configuration done"
