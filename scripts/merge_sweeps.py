#!/usr/bin/python3
"""One sweep.csv from the complete runs of several sweep folders, complete or not (issue 16).

Usage: /usr/bin/python3 scripts/merge_sweeps.py OUT_DIR SWEEP_DIR [SWEEP_DIR ...]

`granflow sweep` writes DIR/sweep.csv only when it ends (not when it is interrupted), and a study
split over several sweep folders (one per width, say) may hold the same run twice. This reads every
run folder of each SWEEP_DIR whose summary.json says it completed (as `granflow sweep` decides:
not interrupted, and at its `until` or stopped at its onset), keeps the first of each (W, D, seed) in the order the folders are given, and writes
OUT_DIR/sweep.csv with the columns scripts/phase_diagram.py and scripts/unstated_table.py read
(channel.width_si, channel.opening_si, seed, folder as an absolute path, onset_time: "none" or the
summary's onset time), and prints how many runs per width it took from each folder.
"""
import csv
import json
import os
import sys


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    out, dirs = argv[1], argv[2:]
    seen, rows, counts = set(), [], {}
    for d in dirs:
        for name in sorted(os.listdir(d)):
            p = os.path.join(d, name, "summary.json")
            if not os.path.isfile(p):
                continue
            s = json.load(open(p))
            # Complete as granflow sweep decides (sweep_plan.cpp, is_complete): not interrupted,
            # and at its until (steps = round(until / dt)) or stopped at its onset.
            tm = s["scene"]["time"]
            if s["interrupted"] or not (s["stopped_at_onset"] or s["steps"] == round(tm["until"] / tm["dt"])):
                continue
            ch = s["scene"]["channel"]
            key = (ch["width"], ch["opening"], s["seed"])
            if key in seen:
                continue
            seen.add(key)
            t = s["onset"]["time"]
            rows.append({"channel.width_si": repr(ch["width"]), "channel.opening_si": repr(ch["opening"]),
                         "seed": s["seed"], "folder": os.path.abspath(os.path.join(d, name)),
                         "onset_time": "none" if t is None else repr(t)})
            c = counts.setdefault((d, round(ch["width"] / 0.002, 3)), [0, 0])
            c[0] += 1
            c[1] += t is not None
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "sweep.csv.part"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    os.replace(os.path.join(out, "sweep.csv.part"), os.path.join(out, "sweep.csv"))
    for (d, width), (n, dense) in sorted(counts.items(), key=lambda kv: (kv[0][1], kv[0][0])):
        print(f"W = {width:g} d: {n} runs ({dense} dense) from {d}")


if __name__ == "__main__":
    main(sys.argv)
