"""Random poses within the coordinate ranges, couplers applied, by OpenSim.

Each independent, unlocked coordinate is drawn uniformly in its range
(ranges wider than 4 m or 4 pi are narrowed to +-1 m or +-pi around the
default value, so that poses stay in the region a model is built for);
locked coordinates keep their default values; then OpenSim's
`Model::assemble` solves the dependent coordinates of the couplers (and
any other constraint), after which each coupler's dependent coordinate is
set to the exact value of its function (the assembler stops within its
1e-9 accuracy, which a 1e-9 m test would see). The assembled coordinates of every pose are
written in radians and metres (`inDegrees=no`) to `poses.mot`, with the
first six poses in `poses_short.mot` (the short run of the timings) and
the poses repeated to 400 frames in `poses_long.mot` (msk's timing run);
the marker positions in ground at each pose are recorded on the way.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .sto import Table, write_mot

LONG_FRAMES = 400


@dataclass
class Poses:
    motion: str
    short: str
    long: str
    table: Table
    frames: int
    short_frames: int
    long_frames: int
    markers: Table | None
    long_table: Table | None = None

    def tiled(self, ctx, m: int) -> str:
        """The first `m` frames of the repeated poses, as a motion file."""
        path = ctx.path(f"poses_{m}.mot")
        t = self.long_table
        write_mot(path, Table(t.labels, t.time[:m], t.data[:m], in_degrees=False, name="random poses"))
        return path


def _exact_couplers(osim, model, state, couplers) -> None:
    """Set each coupler's dependent coordinate to its function of the independent ones.

    The assembler stops within its accuracy (about 1e-9); the file then
    holds the exact coupled values, which is what a kinematics test needs
    (msk recomputes them from the couplers). Passes repeat for chains.
    """
    cs = model.getCoordinateSet()
    for _ in range(3):
        for cc in couplers:
            names = cc.getIndependentCoordinateNames()
            x = osim.Vector(names.size(), 0.0)
            for k in range(names.size()):
                x.set(k, cs.get(names.get(k)).getValue(state))
            scale = osim.PropertyHelper.getValueDouble(cc.getPropertyByName("scale_factor"))
            value = cc.getFunction().calcValue(x) * scale
            cs.get(cc.getDependentCoordinateName()).setValue(state, value, False)


def generate(ctx, n: int, seed: int) -> Poses:
    osim = ctx.osim()
    model, state = ctx.osim_model()
    rng = np.random.default_rng(seed)
    coords = model.getCoordinateSet()
    dependent = set()
    for c in model.getConstraintSet():
        cc = osim.CoordinateCouplerConstraint.safeDownCast(c)
        if cc is not None and c.isEnforced(state):
            dependent.add(cc.getDependentCoordinateName())
    couplers = [osim.CoordinateCouplerConstraint.safeDownCast(c) for c in model.getConstraintSet()]
    couplers = [c for c in couplers if c is not None and c.isEnforced(state)]
    names = [c.getName() for c in coords]
    markers = [m for m in model.getMarkerSet()]
    mlabels = [f"{m.getName()}_{a}" for m in markers for a in ("tx", "ty", "tz")]
    q = np.zeros((n, len(names)))
    mpos = np.zeros((n, len(mlabels)))
    for i in range(n):
        for k, c in enumerate(coords):
            if c.getDefaultLocked() or names[k] in dependent:
                continue
            lo, hi = c.getRangeMin(), c.getRangeMax()
            wide = 4.0 if int(c.getMotionType()) == 2 else 4.0 * np.pi
            if not (np.isfinite(lo) and np.isfinite(hi)) or hi - lo > wide:
                half = 1.0 if int(c.getMotionType()) == 2 else np.pi
                d = c.getDefaultValue()
                lo, hi = max(lo, d - half), min(hi, d + half)
            c.setValue(state, float(rng.uniform(lo, hi)), False)
        model.assemble(state)
        _exact_couplers(osim, model, state, couplers)
        model.realizePosition(state)
        q[i] = [c.getValue(state) for c in coords]
        for k, m in enumerate(markers):
            p = m.getLocationInGround(state)
            mpos[i, 3 * k:3 * k + 3] = [p.get(0), p.get(1), p.get(2)]
    time = np.arange(n) * 0.01
    table = Table(names, time, q, in_degrees=False, name="random poses")
    motion = ctx.path("poses.mot")
    write_mot(motion, table)
    short_n = min(6, n)
    short = ctx.path("poses_short.mot")
    write_mot(short, Table(names, time[:short_n], q[:short_n], in_degrees=False, name="random poses"))
    # msk's timing run: the poses repeated, so that its per-frame cost
    # (microseconds for kinematics) stands out of the start-up's noise.
    reps = max(1, -(-LONG_FRAMES // n))
    long_q = np.tile(q, (reps, 1))
    long = ctx.path("poses_long.mot")
    long_table = Table(names, np.arange(len(long_q)) * 0.01, long_q, in_degrees=False,
                       name="random poses")
    write_mot(long, long_table)
    mtable = Table(mlabels, time, mpos, name="markers") if markers else None
    return Poses(motion, short, long, table, n, short_n, len(long_q), mtable, long_table)
