"""A row of the conformance table: one case, one stage, one quantity.

A row carries what was compared (frames, the worst per-column RMS and its
column), the tolerance and its kind and source, the verdict, and the
per-frame costs of OpenSim and msk measured in the same run.

Verdicts: `pass` (within tolerance), `difference` (outside tolerance, with
the justified reason the case list names), `FAIL` (outside tolerance, no
justification: a defect to route), `failed to run` (either side raised or
exited non-zero; the reason says which and why).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field


@dataclass
class Timing:
    """Wall-clock cost of one side: start-up (s) and steady cost per frame (ms)."""

    startup_s: float | None = None
    per_frame_ms: float | None = None
    frames: int | None = None
    method: str = ""
    upper_bound: bool = False
    # The full run's wall time (s), start-up included: what the ratio falls
    # back to when a per-frame cost is below the timing's resolution.
    whole_s: float | None = None


@dataclass
class Row:
    case: str
    model: str
    stage: str
    quantity: str
    frames: int | None = None
    worst_rms: float | None = None
    worst_column: str = ""
    tolerance: float | None = None
    tolerance_kind: str = ""
    tolerance_source: str = ""
    status: str = "failed to run"
    reason: str = ""
    details: dict = field(default_factory=dict)
    osim: Timing = field(default_factory=Timing)
    msk: Timing = field(default_factory=Timing)
    # Why msk is less than ten times faster here, where the case list says.
    speed_note: str = ""

    def judge(self, known_difference: str | None = None) -> "Row":
        """Set the status from the worst RMS and the tolerance."""
        if self.worst_rms is None or self.tolerance is None:
            return self
        ok = (not math.isnan(self.worst_rms)) and self.worst_rms <= self.tolerance
        if ok:
            self.status = "pass"
        elif known_difference:
            self.status = "difference"
            self.reason = known_difference
        else:
            self.status = "FAIL"
        return self

    def to_json(self) -> dict:
        d = asdict(self)
        for k in ("worst_rms", "tolerance"):
            if isinstance(d[k], float) and not math.isfinite(d[k]):
                d[k] = str(d[k])
        return d


def failed(case: str, model: str, stage: str, quantity: str, reason: str) -> Row:
    """A row for a stage that did not run."""
    return Row(case, model, stage, quantity, status="failed to run", reason=reason)
