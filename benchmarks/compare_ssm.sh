#!/bin/sh
# Learning time against lindermanlab/ssm's ARHMM in the same run (issue 25): for the walk
# sample (data/cmu 35_01-35_04) and the nine shared walks (../shared/data/cmu, subjects 07
# and 35), alternately, ROUNDS times:
#   - ours: build/bin/slds_learn with its defaults under /usr/bin/time (process CPU,
#     user + system, AMC reading and model writing included);
#   - ssm: HMM(K = 2, D = 8, observations = "ar", lags = 2) fitted by 50 EM iterations
#     on PCA-8 of the 56 non-root AMC channels (numpy SVD of the centred frames), CPU
#     time (time.process_time, all threads) of the fit alone, after one warm-up fit so
#     that numba's compilation is not counted; beside it the first fit's CPU and the
#     whole Python process's (imports, AMC reading, PCA and both fits).
#
#   benchmarks/compare_ssm.sh [BUILD_DIR] [SSM_PYTHONPATH] [ROUNDS]
#
# SSM_PYTHONPATH holds ssm (with ssm/cstats built: python3 setup.py build_ext --inplace)
# and autograd source trees, e.g. /work/speed_peer/ssm:/work/speed_peer/autograd; needs
# Debian's python3-numpy, python3-scipy, python3-numba, python3-tqdm, cython3. Without
# them the ssm rows are skipped with a message.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
ssm_path=${2:-}
rounds=${3:-3}
py=/usr/bin/python3
if [ ! -x "$build/bin/slds_learn" ]; then
  echo "compare_ssm: $build/bin/slds_learn not built (cmake --build build --target slds_learn)" >&2
  exit 2
fi
sample="$here/data/cmu/35_01.amc,$here/data/cmu/35_02.amc,$here/data/cmu/35_03.amc,$here/data/cmu/35_04.amc"
shared="$here/../shared/data/cmu"
nine=""
for c in 07_01 07_02 07_05 07_09 07_11 35_01 35_02 35_03 35_04; do
  nine="$nine${nine:+,}$shared/$c.amc"
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/arhmm.py" <<'PYTHON'
import sys, time
import numpy as np
import ssm

def load_amc(path):
    frames, current = [], None
    with open(path) as f:
        for line in f:
            line = line.strip()
            if not line or line[0] in "#:":
                continue
            if line.isdigit():
                current = []
                frames.append(current)
                continue
            parts = line.split()
            if parts[0] != "root":
                current.extend(float(v) for v in parts[1:])
    return np.array(frames)

clips = [load_amc(p) for p in sys.argv[1].split(",")]
stacked = np.vstack(clips)
mean = stacked.mean(axis=0)
_, _, vt = np.linalg.svd(stacked - mean, full_matrices=False)
ys = [(c - mean) @ vt[:8].T for c in clips]
def fit():
    np.random.seed(0)
    hmm = ssm.HMM(2, 8, observations="ar", observation_kwargs=dict(lags=2))
    return hmm.fit(ys, method="em", num_iters=50, verbose=0)
start = time.process_time()
fit()  # first fit: numba's compilation (or its on-disk cache) included
first = time.process_time() - start
start = time.process_time()
lls = fit()
print("%.3f %.3f %d %d %.1f" % (time.process_time() - start, first, stacked.shape[1], stacked.shape[0], lls[-1]))
PYTHON
ssm_ok=1
if [ -z "$ssm_path" ] || ! PYTHONPATH="$ssm_path" $py -c "import ssm" >/dev/null 2>&1; then
  echo "compare_ssm: ssm rows skipped (no importable ssm in SSM_PYTHONPATH='$ssm_path')"
  ssm_ok=0
fi
echo "data round ours_cpu_s(user+sys) user sys maxrss_MB | ssm_fit_cpu_s first_fit_cpu_s channels frames final_ll process_cpu_s"
r=1
while [ "$r" -le "$rounds" ]; do
  for set in sample nine; do
    if [ "$set" = sample ]; then inputs=$sample; else inputs=$nine; fi
    /usr/bin/time -f "%U %S %M" -o "$work/time" "$build/bin/slds_learn" --inputs="$inputs" \
      --model_out="$work/model.json" >/dev/null 2>&1
    ours=$(awk '{printf "%.2f %.2f %.2f %.0f", $1 + $2, $1, $2, $3 / 1024}' "$work/time")
    theirs="-"
    if [ "$ssm_ok" = 1 ]; then
      theirs=$(PYTHONPATH="$ssm_path" OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 /usr/bin/time -f "%U %S" \
        -o "$work/time_ssm" $py "$work/arhmm.py" "$inputs" 2>/dev/null)
      theirs="$theirs $(awk '{printf "%.2f", $1 + $2}' "$work/time_ssm")"
    fi
    echo "$set $r $ours | $theirs"
  done
  r=$((r + 1))
done
