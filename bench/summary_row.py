"""One row of the table `./fftune.sh bench` prints at its end (bench/summary.py); the Python
drivers' side of bench/summary_row.h (same fields, same file: $FFTUNE_BENCH_ROWS)."""
import json
import os


def summary_row(figure, fftune_s, comparison, comparison_s, agreement):
    """comparison_s None: the comparison did not run (agreement says why)."""
    path = os.environ.get("FFTUNE_BENCH_ROWS")
    if not path:
        return
    with open(path, "a") as f:
        f.write(json.dumps({"figure": figure, "fftune_s": fftune_s, "comparison": comparison, "comparison_s": comparison_s,
                            "agreement": agreement}) + "\n")
