"""stationarity: is a point's averaging window steady?  The half-window test.

The window of a run (summary.json's averaging_window, strain w0..w1) is split at its middle;
each half gets the run's mean of a quantity, as the engine averages the whole window (the
rows of timeseries.tsv at w0 <= strain <= w1), with its own ten-block standard error. Over a
point's M runs each half is a point mean with the error rule of every table (the sem over the
runs, not below their mean block sem / sqrt(M); a lone run's block sem). The window is steady
for that quantity when the two halves agree within two combined errors:

    |second - first| <= 2 sqrt(err_first^2 + err_second^2).

A run without its time series (an archive of summaries only) gives no halves; a point none of
whose runs has one says so instead of a verdict.
"""
import math
import os

import numpy as np

from . import analysis as sa

_EDGE = 1e-9   # rows sit on the output grid; the window's ends are on it too


def _block_sem(values, blocks=10):
    """Standard error from `blocks` contiguous block means (fewer with fewer rows; nan with one)."""
    n = min(blocks, len(values))
    if n < 2:
        return math.nan
    means = [float(np.mean(b)) for b in np.array_split(np.asarray(values, dtype=float), n)]
    return float(np.std(means, ddof=1)) / math.sqrt(n)


def run_halves(run, quantity="kappa"):
    """((mean, sem) of the first half, (mean, sem) of the second) of one run's window, or None
    when the run keeps no time series, no window, or no such column."""
    window = (run.summary or {}).get("averaging_window")
    path = run.path("timeseries.tsv")
    if not (isinstance(window, list) and len(window) == 2 and os.path.exists(path)):
        return None
    series = sa.read_timeseries(path)
    if quantity not in series or "strain" not in series:
        return None
    strain, values = series["strain"], series[quantity]
    w0, w1 = float(window[0]), float(window[1])
    middle = 0.5 * (w0 + w1)
    inside = (strain >= w0 - _EDGE) & (strain <= w1 + _EDGE)
    first = values[inside & (strain < middle - _EDGE)]
    second = values[inside & (strain >= middle - _EDGE)]
    if len(first) == 0 or len(second) == 0:
        return None
    return (float(np.mean(first)), _block_sem(first)), (float(np.mean(second)), _block_sem(second))


def _point_mean(halves):
    """A point's mean of one half over its runs and its error, by the tables' rule."""
    means = [h[0] for h in halves]
    m = len(means)
    if m == 1:
        return means[0], halves[0][1]
    sem = float(np.std(means, ddof=1)) / math.sqrt(m)
    blocks = [h[1] for h in halves if math.isfinite(h[1])]
    floor = float(np.mean(blocks)) / math.sqrt(m) if blocks else 0.0
    return float(np.mean(means)), max(sem, floor)


def half_window(point, quantity="kappa"):
    """The half-window test of a point: a dict with first, first_error, second, second_error,
    runs (how many runs had a time series) and steady (True, False, or None where it cannot be
    judged)."""
    pairs = [h for h in (run_halves(r, quantity) for r in point.runs) if h is not None]
    if not pairs:
        return {"runs": 0, "steady": None}
    first, e1 = _point_mean([p[0] for p in pairs])
    second, e2 = _point_mean([p[1] for p in pairs])
    combined = math.hypot(e1, e2)
    steady = None if not math.isfinite(combined) else abs(second - first) <= 2 * combined
    return {"first": first, "first_error": e1, "second": second, "second_error": e2,
            "runs": len(pairs), "steady": steady}


def verdict(test):
    """The table's words for a test: 'steady', 'drifts (first -> second)' or 'no time series'."""
    if test["runs"] == 0:
        return "no time series"
    if test["steady"] is None:
        return "one row per half"
    if test["steady"]:
        return "steady"
    return f"drifts ({test['first']:.4g} -> {test['second']:.4g})"
