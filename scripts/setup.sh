#!/usr/bin/env bash
# Installs what the build needs (Debian 12 packages, with apt-get; as root or via sudo),
# then configures and builds the project in build/ (Release), the Python module included
# (build/python: PYTHONPATH=build/python python3 -c "import slds"). Safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake pkg-config libceres-dev libeigen3-dev libgoogle-glog-dev
          libgflags-dev libgtest-dev libgmock-dev libbenchmark-dev nlohmann-json3-dev
          gnuplot-nox python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest)
missing=()
for package in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" ||
    missing+=("$package")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "== installing: ${missing[*]}"
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends \
    "${missing[@]}"
fi

echo "== configuring and building (build/, Release)"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > build.log 2>&1 ||
  { cat build.log; exit 1; }
cmake --build build -j "$(nproc)" >> build.log 2>&1 || { tail -n 60 build.log; exit 1; }
echo "== build done (log in build.log); programs are in build/bin/"
