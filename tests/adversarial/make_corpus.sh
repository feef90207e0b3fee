#!/bin/sh
# Regenerates the model and shard files of the adversarial corpus from the programs in
# build/bin (the other files are hand-made). Run from the source tree:
#   sh tests/adversarial/make_corpus.sh
# The model is learned from relative paths in files/ so that it resolves its training
# clip in every case folder of tests/adversarial_test.cc.
set -e
BIN=$(pwd)/build/bin
cd tests/adversarial/files
cp ../../../data/cmu/35.asf ../../../data/cmu/35_01.amc .
"$BIN/slds_learn" --inputs=35_01.amc,35_81.amc --asf=35.asf --pca_components=3 --state_dim=3 \
  --refine=false --model_out=model_valid.json > /dev/null
for s in 0 1; do
  "$BIN/slds_evaluate" --model=model_valid.json --inputs=35_81.amc,35_01.amc --asf=35.asf \
    --horizons=1,10 --num_shards=2 --shard_index=$s --summary_json=shard$s.json > /dev/null
done
"$BIN/walker_simulate" --steps=12 --csv_out=walker_header.csv > /dev/null
tail -n +2 walker_header.csv > walker.csv
# Valid detection inputs in other spellings: tab-separated, upper-case extension, none.
tr ',' '\t' < walker_header.csv > walk_tab.csv
cp walker_header.csv WALK.CSV
cp walker_header.csv walk_noext
cp 35_81.amc 35_81_amc_noext
"$BIN/sysid" --input=walker.csv --y_cols=0,1 --order=2 --block_rows=4 \
  --model_out=sysid_model.json > /dev/null 2>&1
rm -f 35.asf 35_01.amc walker.csv walker_header.csv
python3 - <<'PY'
import json
m = json.load(open('model_valid.json'))
def dump(name, obj): open(name, 'w').write(json.dumps(obj, indent=1) + '\n')
v = dict(m); v['format_version'] = 99; dump('model_version99.json', v)
v = dict(m); del v['format_version']; dump('model_no_version.json', v)
text = json.dumps(m, indent=1)
first = m['pca_mean'][0]
open('model_1e999.json', 'w').write(text.replace(json.dumps(first), '1e999', 1) + '\n')
v = json.loads(text); v['linear_x0'][0] = 1e20; dump('model_1e20.json', v)
# Spectral radius 1.5: the first mode's A scaled by 1.5 / rho (rho from A^256).
def mul(A, B):
    return [[sum(A[i][t] * B[t][j] for t in range(len(B))) for j in range(len(B[0]))]
            for i in range(len(A))]
import math
def rho(A):
    M, logs = [r[:] for r in A], 0.0
    for _ in range(8):
        M = mul(M, M); s = max(abs(x) for r in M for x in r) or 1.0
        logs = 2 * logs + math.log(s); M = [[x / s for x in r] for r in M]
    return math.exp(logs / 256)
v = json.loads(text)
A = v['switching']['modes'][0]['model']['A']
scale = 1.5 / rho(A)
v['switching']['modes'][0]['model']['A'] = [[x * scale for x in r] for r in A]
dump('model_unstable.json', v)
s0 = json.load(open('shard0.json'))
v = json.loads(json.dumps(s0)); v['errors'][0]['count'] = -5; v['shard_index'] = 1
dump('shard_negative.json', v)
v = json.loads(json.dumps(s0)); v['run_id'] = '0123456789abcdef'; v['shard_index'] = 1
dump('shard_other_run.json', v)
v = json.loads(json.dumps(s0)); del v['run_id']; dump('shard_no_run_id.json', v)
v = json.loads(json.dumps(s0)); v['program'] = 'ablation_linear_vs_switching'
dump('ablation_shard0.json', v)
dump('shard0_copy.json', s0)
t = json.dumps(s0, indent=1)
open('shard_1e999.json', 'w').write(
    t.replace(json.dumps(s0['errors'][0]['squared_error']), '1e999', 1) + '\n')
# Round two (issue 24): shards edited by hand keep their run id; the merge checks sums.
s1 = json.load(open('shard1.json'))
v = json.loads(json.dumps(s1)); v['errors'] = []; dump('shard_empty_errors.json', v)
v = json.loads(json.dumps(s1))
for e in v['errors']:
    if e['predictor'] == 'linear': e['predictor'] = 'linear2'
dump('shard_renamed.json', v)
v = json.loads(json.dumps(s1))
for e in v['errors']:
    if e['frames'] == 10: e['frames'] = 11
dump('shard_horizon.json', v)
v = json.loads(json.dumps(s1)); v['errors'][0]['count'] = 1e300; dump('shard_count_1e300.json', v)
v = json.loads(json.dumps(s1)); v['intervals'][0]['inside'][0] = v['intervals'][0]['count'] + 5
dump('shard_inside.json', v)
v = json.loads(json.dumps(s1)); v['errors'][0]['squared_error'] *= 1.5; dump('shard_edited.json', v)
v = json.loads(text); v['channels'][3] = 'bogus.rx'; dump('model_bogus_channel.json', v)
v = json.loads(text); v['channels'][3] = v['channels'][2]; dump('model_duplicate_channel.json', v)
v = json.loads(text); v['mode_events'][0] = 'heel_strike:middle'; dump('model_bad_event.json', v)
open('model_version_float.json', 'w').write(
    text.replace('"format_version": %d' % m['format_version'],
                 '"format_version": %d.0' % m['format_version'], 1) + '\n')
PY
