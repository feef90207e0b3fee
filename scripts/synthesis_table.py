#!/usr/bin/env python3
"""The synthesis table of docs/synthesis.md: learns the walk model (35_01-35_04) and the
run model (35_17-35_19) from data/cmu with slds_learn's defaults, synthesizes 600 frames
with seeds 1-5 (slds_synthesize, feet planted, AMC written), and prints the mean over
seeds of every realism figure and gait statistic, raw and planted, for both models,
beside the training clips' mean.

    python3 scripts/synthesis_table.py [--bin build/bin] [--out /tmp/synthesis_table]
"""
import argparse
import json
import os
import subprocess
import sys

GAITS = {"walks": ["35_01", "35_02", "35_03", "35_04"], "runs": ["35_17", "35_18", "35_19"]}


def run(command):
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit(" ".join(command) + " failed:\n" + result.stdout + result.stderr)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--bin", default="build/bin")
    parser.add_argument("--data", default="data/cmu")
    parser.add_argument("--out", default="/tmp/synthesis_table")
    parser.add_argument("--seeds", default="1,2,3,4,5")
    parser.add_argument("--frames", type=int, default=600)
    parser.add_argument("--extra", default="", help="more slds_synthesize flags, e.g. --blend_frames=12")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    seeds = [int(s) for s in args.seeds.split(",")]
    print("| gait | motion | skating (m/s) | penetration (mm) | contact fraction | skate ratio "
          "| step time (s) | step length (m) | speed (m/s) | pose change (deg RMS) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for gait, clips in GAITS.items():
        model = os.path.join(args.out, gait + ".json")
        if not os.path.exists(model):
            inputs = ",".join(os.path.join(args.data, c + ".amc") for c in clips)
            run([os.path.join(args.bin, "slds_learn"), "--inputs=" + inputs,
                 "--model_out=" + model, "--summary_json=" + model + ".learn.json"])
        rows = {}
        for seed in seeds:
            stem = os.path.join(args.out, "%s_seed%d" % (gait, seed))
            run([os.path.join(args.bin, "slds_synthesize"), "--model=" + model,
                 "--frames=%d" % args.frames, "--seed=%d" % seed, "--amc_out=" + stem + ".amc",
                 "--raw_amc_out=" + stem + "_raw.amc", "--summary_json=" + stem + ".json"] +
                args.extra.split())
            with open(stem + ".json") as f:
                summary = json.load(f)
            for key, realism, stats, planting in [
                    ("training clips (mean)", "training_mean", "training_mean", None),
                    ("switching, raw", "switching_raw", "switching_raw", None),
                    ("switching, planted", "switching", "switching", "switching"),
                    ("linear, raw", "linear_raw", "linear_raw", None),
                    ("linear, planted", "linear", "linear", "linear")]:
                r = summary["realism"][realism]
                g = summary["gait_statistics"][stats]
                p = summary["planting"][planting]["pose_change_rms_deg"] if planting else None
                values = [r["skating_mean_mps"], 1000 * r["penetration_mean_m"],
                          r["contact_fraction"], r["skate_ratio"], g["step_time_s"],
                          g["step_length_m"], g["speed_mps"], p]
                rows.setdefault(key, []).append(values)
        for key, samples in rows.items():
            cells = []
            for column in zip(*samples):
                finite = [v for v in column if v is not None]
                cells.append("%.3f" % (sum(finite) / len(finite)) if finite else "-")
            print("| %s | %s | %s |" % (gait, key, " | ".join(cells)))


if __name__ == "__main__":
    main()
