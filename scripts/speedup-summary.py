#!/usr/bin/env python3
"""Issue 4's bar from `bench search` files: the speed-up of T threads over 1 and the actions.

Each argument is a folder holding one round's pair, gpn_t16.json and gpn_t1.json (as
scripts/host-gpn-bench.sh writes them). Prints, per round and planner, the planning time per
case at 1 and 16 threads, the speed-up, actions per case, completion and the mean batch, then
the mean over the rounds.
    scripts/speedup-summary.py r1 r2 r3 [--many gpn_t16.json] [--one gpn_t1.json]
"""
import argparse
import json
import os
import sys


def rows(path):
    try:
        with open(path) as f:
            doc = json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"{path}: {e}")
    if "rows" not in doc:
        sys.exit(f"{path}: no 'rows' (not a bench search file)")
    return {r["method"]: r for r in doc["rows"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("rounds", nargs="+")
    ap.add_argument("--many", default="gpn_t16.json")
    ap.add_argument("--one", default="gpn_t1.json")
    a = ap.parse_args()
    totals = {}
    print("| round | planner | 1 thread s/case | T threads s/case | speed-up | actions 1 / T | change | completion 1 / T | mean batch T |")
    print("| --- | --- | ---: | ---: | ---: | --- | ---: | --- | ---: |")
    for d in a.rounds:
        one, many = rows(os.path.join(d, a.one)), rows(os.path.join(d, a.many))
        for m in sorted(set(one) & set(many)):
            o, t = one[m], many[m]
            s1, st = o["planning_seconds_per_case"], t["planning_seconds_per_case"]
            a1, at = o["actions_per_case"], t["actions_per_case"]
            print(f"| {os.path.basename(d.rstrip('/'))} | {m}-{o['budget']} | {s1:.3f} | {st:.3f} | {s1 / st:.1f}x | "
                  f"{a1:.2f} / {at:.2f} | {100 * (at - a1) / a1:+.1f}% | {100 * o['completion']:.1f}% / "
                  f"{100 * t['completion']:.1f}% | {t['mean_batch']:.2f} |")
            acc = totals.setdefault(m, {"s1": 0, "st": 0, "a1": 0, "at": 0, "n": 0, "budget": o["budget"]})
            for k, v in (("s1", s1), ("st", st), ("a1", a1), ("at", at)):
                acc[k] += v
            acc["n"] += 1
    for m, acc in sorted(totals.items()):
        n = acc["n"]
        print(f"| mean of {n} | {m}-{acc['budget']} | {acc['s1'] / n:.3f} | {acc['st'] / n:.3f} | "
              f"{acc['s1'] / acc['st']:.1f}x | {acc['a1'] / n:.2f} / {acc['at'] / n:.2f} | "
              f"{100 * (acc['at'] - acc['a1']) / acc['a1']:+.1f}% | | |")


if __name__ == "__main__":
    main()
