#!/usr/bin/env python3
"""Realism of the synthesis against the targets of issue 21, over the six CMU groups of
docs/synthesis.md (and, with --bandai, a Bandai walk and run): learns each group's model
with slds_learn's defaults (cached in --out), synthesizes --frames frames with each seed
(slds_synthesize, AMC written), reads the summary JSON and prints

  1. per group and motion (training, switching raw / planted, linear raw / planted) the
     mean over seeds of skating, penetration, contact fraction, foot-speed p99, landing
     ankle, skate ratio, speed and step length, and the maximum over seeds of the foot
     speed maximum;
  2. the targets as ratios to training (met / MISSED) for the planted switching and
     linear syntheses (and the raw ones with --raw).

    python3 scripts/realism_groups.py [--bin build/bin] [--out /tmp/realism_groups] \
        [--extra="--switch_blend_frames=12"] [--json results.json] [--bandai]
"""
import argparse
import concurrent.futures
import json
import os
import subprocess
import sys

CMU = "../shared/data/cmu"
MORE = "../shared/data/cmu_more"
BANDAI = "../shared/data/bandai"
GROUPS = {
    "walk35": (CMU, ["35_01", "35_02", "35_03", "35_04"], ".amc"),
    "run35": (CMU, ["35_17", "35_18", "35_19"], ".amc"),
    "walk07": (CMU, ["07_01", "07_02", "07_09", "07_11"], ".amc"),
    "run09": (CMU, ["09_01", "09_02", "09_04", "09_06", "09_08"], ".amc"),
    "walk05_06_10": (MORE, ["05_01", "06_01", "10_04"], ".amc"),
    "run127": (MORE, ["127_06", "127_07", "127_08"], ".amc"),
}
BANDAI_GROUPS = {
    "walk_bandai": (BANDAI, ["walk_normal_001", "walk_normal_002", "walk_normal_003"], ".bvh"),
    "run_bandai": (BANDAI, ["run_normal_001", "run_normal_002", "run_normal_003"], ".bvh"),
}
MOTIONS = [("training", "training_mean"), ("switching, raw", "switching_raw"),
           ("switching, anchored", "switching_anchored"), ("switching, planted", "switching"),
           ("linear, raw", "linear_raw"), ("linear, anchored", "linear_anchored"),
           ("linear, planted", "linear")]


def run(command):
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit(" ".join(command) + " failed:\n" + result.stdout + result.stderr)


def learn(args, name, group):
    folder, clips, ext = group
    model = os.path.join(args.out, name + ".json")
    if not os.path.exists(model):
        inputs = ",".join(os.path.join(folder, c + ext) for c in clips)
        run([os.path.join(args.bin, "slds_learn"), "--inputs=" + inputs, "--model_out=" + model,
             "--summary_json=" + model + ".learn.json"])
    return model


def synthesize(args, name, model, seed):
    stem = os.path.join(args.run_dir, "%s_seed%d" % (name, seed))
    out = ["--bvh_out=" + stem + ".bvh"] if name.endswith("bandai") else ["--amc_out=" + stem + ".amc"]
    run([os.path.join(args.bin, "slds_synthesize"), "--model=" + model, "--frames=%d" % args.frames,
         "--seed=%d" % seed, "--summary_json=" + stem + ".json"] + out + args.extra.split())
    with open(stem + ".json") as f:
        return json.load(f)


def summarize(summaries):
    """Per motion: mean over seeds (foot-speed max: maximum)."""
    rows = {}
    for label, key in MOTIONS:
        values = {}
        for s in summaries:
            r = s["realism"].get(key)
            g = s.get("gait_statistics", {}).get(key, {})
            if r is None:
                continue
            for field in ["skating_mean_mps", "penetration_mean_m", "contact_fraction",
                          "foot_speed_p99_mps", "foot_speed_max_mps", "landing_ankle_height_m",
                          "skate_ratio"]:
                if field in r:
                    values.setdefault(field, []).append(r[field])
            for field in ["speed_mps", "step_length_m"]:
                if field in g:
                    values.setdefault(field, []).append(g[field])
        if not values:
            continue
        row = {}
        for field, v in values.items():
            row[field] = max(v) if field == "foot_speed_max_mps" else sum(v) / len(v)
        rows[label] = row
    return rows


def targets(rows, label):
    """(text per target, met count, total) for one motion against training."""
    t, m = rows["training"], rows[label]
    out = []
    def ratio(field):
        return m.get(field, float("nan")) / t[field] if t.get(field) else float("nan")
    r = ratio("skating_mean_mps")
    out.append(("%.2f" % r, r <= 1.2))
    pen, pen_t = 1000 * m["penetration_mean_m"], 1000 * t["penetration_mean_m"]
    out.append(("%.2f" % (pen / pen_t if pen_t else float("nan")), pen <= max(1.1 * pen_t, pen_t + 1.0)))
    r = ratio("contact_fraction")
    out.append(("%.2f" % r, 0.8 <= r <= 1.2))
    r = ratio("foot_speed_p99_mps")
    out.append(("%.2f" % r, r <= 1.1))
    mx = m["foot_speed_max_mps"]
    out.append(("%.1f/%.1f" % (mx, t["foot_speed_max_mps"]), mx <= t["foot_speed_max_mps"]))
    if "landing_ankle_height_m" in m and "landing_ankle_height_m" in t:
        d = 100 * (m["landing_ankle_height_m"] - t["landing_ankle_height_m"])
        out.append(("%+.1f" % d, abs(d) <= 1.5))
    else:
        out.append(("-", False))
    return out


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--bin", default="build/bin")
    parser.add_argument("--out", default="/tmp/realism_groups", help="models (cached) and runs")
    parser.add_argument("--tag", default="default", help="subfolder of --out for this run's files")
    parser.add_argument("--seeds", default="1,2,3,4,5")
    parser.add_argument("--frames", type=int, default=600)
    parser.add_argument("--extra", default="", help="more slds_synthesize flags")
    parser.add_argument("--groups", default="", help="comma list (default: the six CMU groups)")
    parser.add_argument("--bandai", action="store_true", help="also the Bandai walk and run")
    parser.add_argument("--raw", action="store_true", help="targets of the raw syntheses too")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--json", default="", help="write the per-group rows here")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    args.run_dir = os.path.join(args.out, args.tag)
    os.makedirs(args.run_dir, exist_ok=True)
    groups = dict(GROUPS)
    if args.bandai:
        groups.update(BANDAI_GROUPS)
    if args.groups:
        every = dict(GROUPS, **BANDAI_GROUPS)
        groups = {g: every[g] for g in args.groups.split(",")}
    seeds = [int(s) for s in args.seeds.split(",")]
    with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        models = dict(zip(groups, pool.map(lambda g: learn(args, g, groups[g]), groups)))
        jobs = {(g, s): pool.submit(synthesize, args, g, models[g], s) for g in groups for s in seeds}
        results = {g: summarize([jobs[(g, s)].result() for s in seeds]) for g in groups}
    print("| group | motion | skating | penetration (mm) | contact | foot p99 | foot max | "
          "landing (cm) | skate ratio | speed | step length |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for g, rows in results.items():
        for label, row in rows.items():
            def cell(field, scale=1.0, fmt="%.3f"):
                return fmt % (scale * row[field]) if field in row else "-"
            print("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
                g, label, cell("skating_mean_mps"), cell("penetration_mean_m", 1000, "%.2f"),
                cell("contact_fraction", 1, "%.2f"), cell("foot_speed_p99_mps", 1, "%.2f"),
                cell("foot_speed_max_mps", 1, "%.2f"), cell("landing_ankle_height_m", 100, "%.2f"),
                cell("skate_ratio"), cell("speed_mps"), cell("step_length_m")))
    names = ["skating <= 1.2x", "penetration <= 1.1x (or +1 mm)", "contact 0.8-1.2x",
             "foot p99 <= 1.1x", "foot max <= training max", "landing within 1.5 cm"]
    labels = ["switching, planted", "linear, planted"]
    if args.raw:
        labels = ["switching, raw", "switching, anchored"] + labels + ["linear, raw", "linear, anchored"]
    for label in labels:
        print("\n%s (ratio to training):\n" % label)
        print("| target | " + " | ".join(results) + " |")
        print("|---|" + "---|" * len(results))
        if any(label not in rows for rows in results.values()):
            continue
        cells = {g: targets(rows, label) for g, rows in results.items()}
        for i, name in enumerate(names):
            print("| %s | %s |" % (name, " | ".join(
                "%s %s" % (cells[g][i][0], "met" if cells[g][i][1] else "MISSED") for g in results)))
        met = sum(c[1] for g in results for c in cells[g])
        print("\n%s: %d of %d met" % (label, met, len(names) * len(results)))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=1)


if __name__ == "__main__":
    main()
