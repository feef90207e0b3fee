#!/bin/sh
# Subspace identification of the DaISy dryer (order 4, 15 block rows, rows 0-599 with their
# means removed) by build/bin/sysid and by SLICOT IB01AD/IB01BD through GNU Octave's control
# package (n4sid), in the same run; prints both times and the ratio ours / SLICOT.
#
#   benchmarks/compare_slicot.sh [BUILD_DIR] [DRYER_FILE]
#
# Times are best-of wall times of the identification alone, taken the same way on both
# sides: sysid's identification_seconds (fastest of 20 identifications, file reading and
# validation fits outside) against Octave's fastest of 60 single calls of n4sid. The
# ratio uses those two. Octave's fastest mean over 20 consecutive calls (of 3 x 20, the
# figure this script reported before) is printed beside it: it counts every
# interruption of a loaded machine (20-50 % slower than the fastest call at a load of
# 4 on 2 cores). Needs `octave` and `octave-control` (Debian: apt-get install octave
# octave-control); skipped with a message without them.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
dryer=${2:-$here/../shared/data/sysid/dryer.dat}
if [ ! -x "$build/bin/sysid" ]; then
  echo "compare_slicot: $build/bin/sysid not built (cmake --build build --target sysid)" >&2
  exit 2
fi
if [ ! -r "$dryer" ]; then
  echo "compare_slicot: $dryer not found (the DaISy dryer, shared/data/sysid)" >&2
  exit 2
fi
if ! command -v octave >/dev/null 2>&1 ||
   ! octave --no-gui --quiet --eval "pkg load control" >/dev/null 2>&1; then
  echo "compare_slicot: skipped, GNU Octave with the control package is not installed" \
       "(apt-get install octave octave-control)"
  exit 0
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$build/bin/sysid" --input="$dryer" --u_cols=0 --y_cols=1 --order=4 --block_rows=15 \
  --estimation_rows=0:600 --validation_rows=600:1000 --timing_repeats=20 \
  --summary_json="$work/sysid.json" >/dev/null 2>&1
ours=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['identification_seconds'])" \
  "$work/sysid.json")
fits=$(python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print('%.2f / %.2f' % (s['fit_simulation'], s['fit_one_step']))" \
  "$work/sysid.json")
cat > "$work/slicot.m" <<OCTAVE
pkg load control
data = load('$dryer');
u = data(1:600, 1); y = data(1:600, 2);
u = u - mean(u); y = y - mean(y);
dat = iddata(y, u, 1);
sys = n4sid(dat, 4, 's', 15);  % warm-up
best = inf;
best_mean = inf;
for trial = 1:3
  t = tic;
  for k = 1:20
    t1 = tic;
    sys = n4sid(dat, 4, 's', 15);
    best = min(best, toc(t1));
  end
  best_mean = min(best_mean, toc(t) / 20);
end
printf('%.9g %.9g\n', best, best_mean);
OCTAVE
slicot=$(octave --no-gui --quiet "$work/slicot.m" 2>/dev/null | tail -n 1)
python3 - "$ours" "$slicot" "$fits" <<'PY'
import sys
ours, fits = float(sys.argv[1]), sys.argv[3]
slicot, slicot_mean = (float(v) for v in sys.argv[2].split())
print("dryer, order 4, s = 15, 600 samples")
print("  sysid (ours):         %.3f ms  (validation fits %s %%)" % (ours * 1e3, fits))
print("  SLICOT IB01AD/BD:     %.3f ms  (Octave control n4sid; mean of 20 calls %.3f ms)"
      % (slicot * 1e3, slicot_mean * 1e3))
print("  ratio ours / SLICOT:  %.2f  (against the mean of 20: %.2f)"
      % (ours / slicot, ours / slicot_mean))
PY
