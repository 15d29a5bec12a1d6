"""Signals as CSV (the columns fftuned reads and writes) and small helpers."""
from __future__ import annotations

import csv
import io
import math
from typing import Dict, List, Mapping, Optional, Sequence

from .records import Signal

#: the column order fftuned writes; uploads accept any order
CSV_COLUMNS = ("t", "r", "y", "e", "u_ff", "u_fb")


def _channels(values: Signal) -> List[Sequence[float]]:
    """[x0, x1, …] → one channel; [[ch0…], [ch1…]] → several."""
    if len(values) and isinstance(values[0], (list, tuple)):
        return list(values)  # type: ignore[arg-type]
    return [values]  # type: ignore[list-item]


def signals_to_csv(signals: Mapping[str, Signal], sample_time: Optional[float] = None) -> str:
    """CSV with a header row (``t``? then ``r, y, e, u_ff, u_fb`` as given; MIMO ``e_0, e_1, …``).

    Numbers are written with 17 significant digits (Python's repr), so they read back bit-exact.
    With ``sample_time`` a ``t`` column k·T is added (fftuned checks it steps by the axis's).
    """
    columns: List[str] = []
    data: List[Sequence[float]] = []
    names = [n for n in CSV_COLUMNS if n in signals] + [n for n in signals if n not in CSV_COLUMNS]
    for name in names:
        chans = _channels(signals[name])
        if len(chans) == 1:
            columns.append(name)
            data.append(chans[0])
        else:
            for i, ch in enumerate(chans):
                columns.append("%s_%d" % (name, i))
                data.append(ch)
    if not data:
        raise ValueError("no signals to write")
    n = len(data[0])
    for name, column in zip(columns, data):
        if len(column) != n:
            raise ValueError("signal %s has %d samples, %s has %d" % (name, len(column), columns[0], n))
    if sample_time is not None and "t" not in signals:
        columns.insert(0, "t")
        data.insert(0, [k * sample_time for k in range(n)])
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(columns)
    for k in range(n):
        writer.writerow([repr(float(column[k])) for column in data])
    return out.getvalue()


def parse_csv(text: str) -> Dict[str, List[float]]:
    """A CSV with a header row (as fftuned answers it) → {column: values}."""
    reader = csv.reader(io.StringIO(text.lstrip("\ufeff")))
    try:
        header = [h.strip() for h in next(reader)]
    except StopIteration:
        return {}
    columns: Dict[str, List[float]] = {h: [] for h in header}
    for row in reader:
        if not row:
            continue
        for h, cell in zip(header, row):
            columns[h].append(float(cell))
    return columns


def rms(values: Sequence[float]) -> float:
    """Root mean square of one channel."""
    if not values:
        return 0.0
    return math.sqrt(sum(v * v for v in values) / len(values))
