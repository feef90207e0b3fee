#!/usr/bin/env python3
"""Leave-one-subject-out choice among synthesis variants, from realism_groups.py --json
files: per fold (subject 35's walk and run, 07, 09, 05/06/10, 127) the variant with the
most issue-21 targets met (switching, planted) on the other subjects' groups (ties: the
lower mean log skating ratio), scored on the held-out subject; also each variant's count
over all six groups and over the Bandai walk and run when present.

    python3 scripts/realism_loso.py before.json hor_c0.25.json hor_c0.5.json ...
"""
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from realism_groups import targets  # noqa: E402

LABEL = "switching, planted"
FOLDS = {"35": ["walk35", "run35"], "07": ["walk07"], "09": ["run09"],
         "05/06/10": ["walk05_06_10"], "127": ["run127"]}
BANDAI = ["walk_bandai", "run_bandai"]


def score(rows, groups):
    groups = [g for g in groups if g in rows]
    met = sum(sum(ok for _, ok in targets(rows[g], LABEL)) for g in groups)
    skate = sum(math.log(rows[g][LABEL]["skating_mean_mps"] / rows[g]["training"]["skating_mean_mps"])
                for g in groups)
    return met, -skate / max(1, len(groups))


def main():
    if len(sys.argv) < 2:
        sys.exit("usage: realism_loso.py RESULTS.json ...")
    data = {}
    for path in sys.argv[1:]:
        with open(path) as f:
            data[os.path.basename(path)[:-5] if path.endswith(".json") else path] = json.load(f)
    total = 0
    for held, groups in FOLDS.items():
        others = [g for f, gs in FOLDS.items() if f != held for g in gs]
        best = max(data, key=lambda t: score(data[t], others))
        met = score(data[best], groups)[0]
        total += met
        print("held out %-9s chosen %-16s held-out met %d of %d" % (held, best, met, 6 * len(groups)))
    print("held-out total %d of 36" % total)
    six = [g for gs in FOLDS.values() for g in gs]
    for t, rows in data.items():
        print("%-16s six groups %2d of 36 met, Bandai %d of 12" % (t, score(rows, six)[0], score(rows, BANDAI)[0]))


if __name__ == "__main__":
    main()
