"""Muscle path lengths and moment arms at the random poses.

OpenSim's AnalyzeTool with a MuscleAnalysis (`compute_moments` on, the
case's `moment_arm_coordinates`, default `all`) on the poses, against
`msk-model muscle-analysis --setup` on the same setup; the
`_MuscleAnalysis_Length.sto` files and every `_MomentArm_<coordinate>.sto`
are compared column by column. Tolerance 1e-6 m for both: OpenSim's own
for path lengths (`testGeometryPathWrapping.cpp`, "Muscle lengths"),
applied to moment arms too because both tools compute OpenSim's
unit-tension moment arm (`MomentArmSolver.cpp`) of the same path.
"""

from __future__ import annotations

import glob
import math
import os

from ..compare import column_rms, worst
from ..rows import Row
from ..runner import two_window
from .kinematics import analyze_setup, osim_analysis

PATH_TOL = 1e-6


def _muscle_analysis(coords: str) -> str:
    return f"""    <MuscleAnalysis name="MuscleAnalysis">
      <on>true</on><start_time>-1e6</start_time><end_time>1e6</end_time>
      <step_interval>1</step_interval><in_degrees>true</in_degrees>
      <muscle_list>all</muscle_list>
      <moment_arm_coordinate_list>{coords}</moment_arm_coordinate_list>
      <compute_moments>true</compute_moments>
    </MuscleAnalysis>"""


def run(ctx, spec) -> list[Row]:
    model, _ = ctx.osim_model()
    if model.getMuscles().getSize() == 0:
        return []
    poses = ctx.poses(spec)
    coords = spec.get("moment_arm_coordinates", "all")
    if isinstance(coords, list):
        coords = " ".join(coords)
    name = "conformance"
    rows = [
        Row(ctx.name, ctx.model_label, "paths", "muscle lengths (m)", tolerance=PATH_TOL,
            tolerance_kind="m, RMS per muscle",
            tolerance_source="opensim-core testGeometryPathWrapping.cpp"),
        Row(ctx.name, ctx.model_label, "paths", f"moment arms (m; {coords if len(coords) < 40 else coords[:37] + '...'})",
            tolerance=PATH_TOL, tolerance_kind="m, RMS per muscle and coordinate",
            tolerance_source="path-length tolerance (same unit-tension formula)"),
    ]
    setups = {}

    def make_setup(tag, motion):
        res = ctx.folder("osim", f"paths_{tag}")
        setup = ctx.path("osim", f"paths_{tag}.xml")
        with open(setup, "w") as f:
            f.write(analyze_setup(name, ctx.model_path, motion, res, _muscle_analysis(coords)))
        setups[tag] = (setup, res)
        return setup, res
    make_setup("long", poses.long)
    with ctx.side("OpenSim"):
        timing, _ = osim_analysis(ctx, poses, make_setup)
    mdir, tdir = ctx.folder("msk", "paths"), ctx.folder("msk", "paths_timing")

    def analysis_run(which, folder, log=None):
        return lambda: ctx.msk.run("msk-model", ["muscle-analysis", "--setup", setups[which][0],
                                                 "--out-dir", folder], log=log)
    with ctx.side("msk"):
        analysis_run("full", mdir, "paths.log")()
        mtiming = two_window(analysis_run("long", tdir), poses.long_frames,
                             analysis_run("short", tdir), poses.short_frames, repeats=3)
    for r in rows:
        r.osim, r.msk, r.frames = timing, mtiming, poses.frames
    from ..sto import read_table
    prefix = f"{name}_MuscleAnalysis_"
    theirs_len = read_table(os.path.join(setups["full"][1], prefix + "Length.sto"))
    mine_len_path = os.path.join(mdir, prefix + "Length.sto")
    if not os.path.exists(mine_len_path):
        rows[0].status = rows[1].status = "FAIL"
        rows[0].reason = rows[1].reason = f"msk wrote no {prefix}Length.sto"
        return rows
    w = worst(column_rms(read_table(mine_len_path), theirs_len))
    rows[0].worst_rms, rows[0].worst_column = (w.rms, w.label) if w else (math.nan, "")
    worst_ma, worst_col, missing, files = 0.0, "", [], 0
    for path in sorted(glob.glob(os.path.join(setups["full"][1], prefix + "MomentArm_*.sto"))):
        coord = os.path.basename(path)[len(prefix) + len("MomentArm_"):-4]
        mine_path = os.path.join(mdir, os.path.basename(path))
        if not os.path.exists(mine_path):
            missing.append(coord)
            continue
        files += 1
        w = worst(column_rms(read_table(mine_path), read_table(path)))
        if w and (math.isnan(w.rms) or w.rms > worst_ma or not worst_col):
            worst_ma, worst_col = w.rms, f"{coord}: {w.label}"
    rows[1].worst_rms, rows[1].worst_column = worst_ma, worst_col
    rows[1].details = {"moment_arm_files": files, "missing_in_msk": missing}
    if worst_col and worst_ma > PATH_TOL:
        coord, muscle = worst_col.split(": ", 1)
        theirs_ma = read_table(os.path.join(setups["full"][1], f"{prefix}MomentArm_{coord}.sto"))
        mine_ma = read_table(os.path.join(mdir, f"{prefix}MomentArm_{coord}.sto"))
        d_osim, d_msk = _departure_from_length_derivative(
            ctx, poses, muscle, coord, theirs_ma.column(muscle), mine_ma.column(muscle))
        rows[1].details["length_derivative_check"] = {
            "pair": worst_col, "osim_unit_tension_vs_dLdq": d_osim, "msk_vs_dLdq": d_msk}
        rows[1].reason = (
            f"{worst_col}: OpenSim's unit-tension moment arm is {d_osim:.2g} m RMS from -dL/dq "
            f"of its own path (central differences), msk's {d_msk:.2g} m")
    for r in rows:
        note = r.reason
        r.judge(spec.get("known_difference"))
        if note and r.reason != note:
            r.reason = f"{r.reason} ({note})"
        elif note:
            r.reason = note
    if missing:
        rows[1].status = "FAIL"
        rows[1].reason = f"msk wrote no moment-arm file for {len(missing)} coordinates ({', '.join(missing[:5])})"
    return rows


def _departure_from_length_derivative(ctx, poses, muscle, coord, theirs, mine, h=1e-6):
    """RMS over the poses of each tool's moment arm minus OpenSim's -dL/dq (central differences).

    The coordinate is moved by +-h with the others held and the model's
    constraints re-assembled, so a coupler's dependent coordinate follows.
    """
    model, state = ctx.osim_model()
    coords = list(model.getCoordinateSet())
    target = model.getCoordinateSet().get(coord)
    path = model.getMuscles().get(muscle)
    constrained = model.getConstraintSet().getSize() > 0

    def length(i, dq):
        for c, v in zip(coords, poses.table.data[i]):
            c.setValue(state, float(v), False)
        target.setValue(state, target.getValue(state) + dq, False)
        if constrained:
            model.assemble(state)
        model.realizePosition(state)
        return path.getLength(state)

    d_osim = d_msk = 0.0
    n = min(poses.frames, len(theirs), len(mine))
    for i in range(n):
        dldq = -(length(i, h) - length(i, -h)) / (2.0 * h)
        d_osim += (theirs[i] - dldq) ** 2
        d_msk += (mine[i] - dldq) ** 2
    return math.sqrt(d_osim / n), math.sqrt(d_msk / n)
