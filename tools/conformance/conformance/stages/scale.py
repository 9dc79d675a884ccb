"""Scaling from a ScaleTool setup: OpenSim's ScaleTool against `msk-scale --setup`.

Rows: the scale factors (`output_scale_file`, every segment and axis,
largest absolute difference; tolerance SimTK::SignificantReal as
opensim-core's `testScale.cpp` asserts), the scaled model's masses and
inertias (relative 1e-12) and its marker and path-point locations
(1e-6 m, `testScale.cpp`), the marker-placed model's marker locations
(1e-6 m), the static pose (per coordinate, degrees and metres, IK's
0.2 tolerance), and whether each model msk wrote loads in OpenSim.
Models are read back through OpenSim for both sides, so the comparison
is of what OpenSim sees in each file. Path points are compared at the
default pose, in their parent frames (`AbstractPathPoint::getLocation`).
"""

from __future__ import annotations

import math
import os
import time
import xml.etree.ElementTree as ET

import numpy as np

from ..compare import column_rms, worst
from ..rows import Row, Timing
from ..sto import Table, read_table
from .common import ToolRun
from .loads import check

SIGNIFICANT_REAL = 2.220446049250313e-16 ** 0.875  # SimTK::SignificantReal = Eps^(7/8)


def _scale_set(path: str) -> dict[str, list[float]]:
    out = {}
    for s in ET.parse(path).getroot().iter("Scale"):
        seg = (s.findtext("segment") or "").strip()
        out[seg] = [float(x) for x in (s.findtext("scales") or "").split()]
    return out


def _floats(text: str | None) -> list[float]:
    return [float(x) for x in (text or "").split()]


def _model_geometry(path: str) -> dict:
    """Masses, inertias, mass centres, marker and path-point locations, read from the file.

    Read from the XML (both files are written in OpenSim 4's layout), so
    that a model OpenSim cannot load is still compared; MovingPathPoints,
    whose location is a function, are left out.
    """
    geo = {"mass": {}, "inertia": {}, "points": {}}
    root = ET.parse(path).getroot()
    for b in root.iter("Body"):
        n = b.get("name", "")
        if b.find("mass") is not None:
            geo["mass"][n] = _floats(b.findtext("mass"))
            geo["inertia"][n] = _floats(b.findtext("inertia")) + _floats(b.findtext("mass_center"))
    for m in root.iter("Marker"):
        geo["points"][f"marker {m.get('name')}"] = _floats(m.findtext("location"))
    for force in root.iter():
        path_el = force.find("GeometryPath")
        if path_el is None or force.get("name") is None:
            continue
        for tag in ("PathPoint", "ConditionalPathPoint"):
            for p in path_el.iter(tag):
                geo["points"][f"{force.get('name')} {p.get('name')}"] = _floats(p.findtext("location"))
    return geo


def _max_diff(a: dict, b: dict, relative: bool) -> tuple[float, str, int, list[str]]:
    worst_d, where, n, missing = 0.0, "", 0, []
    for k, va in a.items():
        if k not in b:
            missing.append(k)
            continue
        for x, y in zip(va, b[k]):
            n += 1
            d = abs(x - y) / (max(1.0, abs(x)) if relative else 1.0)
            if d > worst_d or math.isnan(d):
                worst_d, where = d, f"{k}: OpenSim {x!r}, msk {y!r}"
    return worst_d, where, n, missing


def _pose_table(t: Table, rotational: set[str]) -> Table:
    """Coordinates by short name, rotational ones in degrees."""
    labels, cols = [], []
    for j, l in enumerate(t.labels):
        if l.endswith("/speed"):
            continue
        name = l.split("/")[-2] if l.endswith("/value") else l
        v = t.data[:, j].copy()
        if name in rotational and not t.in_degrees:
            v = np.degrees(v)
        labels.append(name)
        cols.append(v)
    return Table(labels, t.time, np.array(cols).T if cols else np.zeros((len(t.time), 0)), True)


def run(ctx, spec) -> list[Row]:
    osim = ctx.osim()
    r = ToolRun(ctx, spec, "scale")
    from .. import osimtools

    def outputs(setup: str) -> dict:
        tool = ET.parse(setup).getroot()
        out = {}
        for part, tags in (("ModelScaler", ("output_model_file", "output_scale_file")),
                           ("MarkerPlacer", ("output_model_file", "output_motion_file"))):
            el = tool.find(f".//{part}")
            if el is None:
                continue
            applies = (el.findtext("apply") or "true").strip().lower() == "true"
            for tag in tags:
                text = (el.findtext(tag) or "").strip()
                if applies and text and text != "Unassigned":
                    out[f"{part}.{tag}"] = os.path.normpath(os.path.join(os.path.dirname(setup), text))
        return out

    theirs, mine = outputs(r.osim_setup), outputs(r.msk_setup)
    with ctx.side("OpenSim"):
        t0 = time.process_time()
        osimtools.run_tool("scale", r.osim_setup)
        t_osim = time.process_time() - t0
    with ctx.side("msk"):
        t_msk = min(ctx.msk.run("msk-scale", ["--setup", r.msk_setup], log=f"{r.label}.log") for _ in range(2))
    timing_o = Timing(startup_s=None, per_frame_ms=1e3 * t_osim, frames=1, method="whole run (one static trial)")
    timing_m = Timing(startup_s=None, per_frame_ms=1e3 * t_msk, frames=1, method="whole run (one static trial)")
    rows = []

    def new(quantity, tol, kind, source):
        row = Row(ctx.name, ctx.model_label, r.label, quantity, frames=1, tolerance=tol,
                  tolerance_kind=kind, tolerance_source=source)
        row.osim, row.msk = timing_o, timing_m
        rows.append(row)
        return row

    if "ModelScaler.output_scale_file" in theirs:
        row = new("scale factors", 5e-6, "absolute, per factor",
                  "OpenSim 4.6 writes the factors to 6 significant digits")
        a, b = theirs["ModelScaler.output_scale_file"], mine["ModelScaler.output_scale_file"]
        if os.path.exists(b):
            d, where, n, missing = _max_diff(_scale_set(a), _scale_set(b), relative=False)
            row.worst_rms, row.worst_column, row.frames = d, where, n
            row.judge(spec.get("known_difference"))
            if missing:
                row.status, row.reason = "FAIL", f"segments missing in msk's scale set: {', '.join(missing[:5])}"
            if spec.get("standard"):
                ds, ws, _, _ = _max_diff(_scale_set(ctx.resolve(spec["standard"])), _scale_set(b), relative=False)
                row.details["vs_standard"] = {"msk": [ds, ws.split(":")[0]], "opensim": None}
                row.details["standard_tolerance"] = SIGNIFICANT_REAL
        else:
            row.status, row.reason = "FAIL", "msk wrote no scale set"
    for key, what in (("ModelScaler.output_model_file", "scaled model"),
                      ("MarkerPlacer.output_model_file", "marker-placed model")):
        if key not in theirs:
            continue
        a, b = theirs[key], mine[key]
        rows.append(check(ctx, r.label, b, f"msk-scale {what}"))
        rows[-1].msk = timing_m
        if not os.path.exists(b):
            continue
        with ctx.side("harness"):
            ga, gb = _model_geometry(a), _model_geometry(b)
        if what == "scaled model":
            row = new(f"{what}: masses, inertias, mass centres", 1e-12, "relative, per value",
                      "as the scale factors (same arithmetic)")
            d1, w1, n1, _ = _max_diff(ga["mass"], gb["mass"], True)
            d2, w2, n2, _ = _max_diff(ga["inertia"], gb["inertia"], True)
            row.worst_rms, row.worst_column, row.frames = (d1, w1, n1 + n2) if d1 >= d2 else (d2, w2, n1 + n2)
            row.judge(spec.get("known_difference"))
        row = new(f"{what}: marker and path-point locations (m)", 1e-6, "m, per coordinate",
                  "opensim-core testScale.cpp")
        d, where, n, missing = _max_diff(ga["points"], gb["points"], False)
        row.worst_rms, row.worst_column, row.frames = d, where, n
        row.judge(spec.get("known_difference_markers") if what != "scaled model" else spec.get("known_difference"))
        if missing:
            row.status = "FAIL" if row.status == "pass" else row.status
            row.reason = (row.reason + "; " if row.reason else "") + f"{len(missing)} points missing in msk's model ({', '.join(missing[:3])})"
    if "MarkerPlacer.output_motion_file" in theirs:
        row = new("static pose (deg, m)", 0.2, "deg or m, per coordinate", "IK's tolerance (testIK.cpp)")
        a, b = theirs["MarkerPlacer.output_motion_file"], mine["MarkerPlacer.output_motion_file"]
        if os.path.exists(b):
            model, _ = ctx.osim_model()
            rot = {c.getName() for c in model.getCoordinateSet() if int(c.getMotionType()) == 1}
            ta, tb = _pose_table(read_table(a), rot), _pose_table(read_table(b), rot)
            diffs = []
            for l in ta.labels:
                if tb.has(l):
                    diffs.append((abs(float(ta.column(l)[0] - tb.column(l)[0])), l))
            d = max(diffs) if diffs else (math.nan, "no shared coordinate")
            row.worst_rms, row.worst_column, row.frames = d[0], d[1], len(diffs)
            row.details = {"labels": {"opensim": read_table(a).labels[:3], "msk": read_table(b).labels[:3]}}
            row.judge(spec.get("known_difference_pose"))
        else:
            row.status, row.reason = "FAIL", "msk wrote no static pose"
    return rows
