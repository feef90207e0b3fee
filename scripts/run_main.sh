#!/usr/bin/env bash
# The main job: set-up and build (scripts/setup.sh), then the main experiment, which
# writes its figures, tables and report into results/. Extra arguments go to the
# program (e.g. --data_dir=../shared/data/cmu to use every shared clip).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
mkdir -p results
echo "== running the main experiment (results/)"
build/bin/main_job --output_dir=results "$@"
