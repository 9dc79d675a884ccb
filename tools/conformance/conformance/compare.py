"""Per-column RMS of a result against a standard, as OpenSim measures it.

`column_rms` follows `Storage::compareColumnRMS` (opensim-core
`OpenSim/Common/Storage.cpp`): the standard is interpolated at the
result's times by an interpolating natural cubic spline (OpenSim's
`GCVSpline(3, ...)` with error variance 0), over the time range both
cover, and the sum of squares is divided by `endIndex - startIndex`
(the number of compared rows minus one). Columns are matched by label.
When both tables share their time grid the spline is the identity and
is skipped.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .sto import Table


def natural_cubic(x: np.ndarray, y: np.ndarray, at: np.ndarray) -> np.ndarray:
    """Interpolating natural cubic spline through (x, y), evaluated at `at`."""
    n = len(x)
    if n == 1:
        return np.full(len(at), y[0])
    if n == 2:
        return np.interp(at, x, y)
    h = np.diff(x)
    # Second derivatives m with m[0] = m[n-1] = 0 (natural ends): Thomas algorithm.
    a = h[:-1].copy()
    b = 2.0 * (h[:-1] + h[1:])
    c = h[1:].copy()
    d = 6.0 * ((y[2:] - y[1:-1]) / h[1:] - (y[1:-1] - y[:-2]) / h[:-1])
    for i in range(1, len(b)):
        w = a[i] / b[i - 1]
        b[i] -= w * c[i - 1]
        d[i] -= w * d[i - 1]
    m_inner = np.zeros(len(b))
    m_inner[-1] = d[-1] / b[-1]
    for i in range(len(b) - 2, -1, -1):
        m_inner[i] = (d[i] - c[i] * m_inner[i + 1]) / b[i]
    m = np.concatenate([[0.0], m_inner, [0.0]])
    k = np.clip(np.searchsorted(x, at, side="right") - 1, 0, n - 2)
    dx = at - x[k]
    hk = h[k]
    slope = (y[k + 1] - y[k]) / hk - hk * (2.0 * m[k] + m[k + 1]) / 6.0
    return y[k] + slope * dx + m[k] / 2.0 * dx**2 + (m[k + 1] - m[k]) / (6.0 * hk) * dx**3


@dataclass
class ColumnRms:
    label: str
    rms: float
    rows: int


def _index_at_or_before(time: np.ndarray, t: float) -> int:
    return max(int(np.searchsorted(time, t, side="right")) - 1, 0)


def column_rms(result: Table, standard: Table, labels: list[str] | None = None,
               angle_wrap: set[str] | None = None) -> list[ColumnRms]:
    """RMS of `result - standard` per shared column (OpenSim's metric).

    `angle_wrap` names columns in degrees whose differences are taken
    modulo 360 (body-fixed angles that may be reported as +180 or -180).
    """
    shared = [l for l in (labels or result.labels) if result.has(l) and standard.has(l)]
    t = result.time
    ts = standard.time
    t0 = max(t[0], ts[0])
    t1 = min(t[-1], ts[-1])
    start = _index_at_or_before(t, t0)
    if t[start] < t0:
        start += 1
    end = _index_at_or_before(t, t1)
    if end < start:
        return [ColumnRms(l, math.nan, 0) for l in shared]
    at = t[start : end + 1]
    same_grid = len(ts) == len(t) and np.allclose(ts, t, rtol=0.0, atol=1e-9)
    out = []
    divisor = max(end - start, 1)
    for label in shared:
        r = result.column(label)[start : end + 1]
        s = standard.column(label)
        if same_grid:
            s_at = s[start : end + 1]
        else:
            s_at = natural_cubic(ts, s, at)
        diff = r - s_at
        if angle_wrap and label in angle_wrap:
            diff = (diff + 180.0) % 360.0 - 180.0
        if np.all(np.isnan(r)) and np.all(np.isnan(s_at)):
            out.append(ColumnRms(label, 0.0, len(at)))
            continue
        out.append(ColumnRms(label, float(math.sqrt(np.sum(diff * diff) / divisor)), len(at)))
    return out


def worst(rms: list[ColumnRms]) -> ColumnRms | None:
    """The column with the largest RMS (NaN counts as the worst)."""
    if not rms:
        return None
    return max(rms, key=lambda c: math.inf if math.isnan(c.rms) else c.rms)
