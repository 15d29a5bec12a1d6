#!/usr/bin/python3
"""The one table of `./fftune.sh bench`: every row the drivers appended to the rows file
(bench/summary_row.h, bench/summary_row.py), in the order they ran. For a comparison with an
oracle or a peer the ratio is comparison time / fftune time (how many times faster fftune is);
for a target it is target / fftune time (the headroom; below 1 the target is missed).
usage: summary.py ROWS [--machine TEXT]
"""
import json
import sys


def duration(seconds):
    if seconds is None:
        return "not run"
    if seconds >= 10.0:
        return "%.2f s" % seconds
    ms = 1e3 * seconds
    if ms >= 100:
        return "{:,.0f} ms".format(ms).replace(",", " ")
    if ms >= 1:
        return "%.1f ms" % ms
    return "%.3f ms" % ms


def main():
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    rows = [json.loads(line) for line in open(sys.argv[1]) if line.strip()]
    machine = sys.argv[sys.argv.index("--machine") + 1] if "--machine" in sys.argv else None
    print()
    print("## fftune bench: every figure of this run" + (" (%s)" % machine if machine else ""))
    print()
    print("| figure | fftune | comparison | its time | ratio | agreement / target |")
    print("| --- | --- | --- | --- | --- | --- |")
    for r in rows:
        c = r["comparison_s"]
        ratio = "—" if c is None or r["fftune_s"] <= 0 else "%.3g×" % (c / r["fftune_s"])
        print("| %s | %s | %s | %s | %s | %s |" % (r["figure"], duration(r["fftune_s"]), r["comparison"],
                                                 "≤ " + duration(c) if r["comparison"] == "target" and c is not None else duration(c),
                                                 ratio, r["agreement"]))
    print()
    print("%d figures; ratio = comparison / fftune (for a target: bound / fftune, ≥ 1 met)." % len(rows))


if __name__ == "__main__":
    main()
