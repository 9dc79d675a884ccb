"""Kinematics at random poses: model markers and body mass centres and orientations.

Markers: OpenSim's `Marker::getLocationInGround` at each assembled pose
(through the Python API, full precision) against `msk-model markers`
written as `.trc` (round-trip precision). Tolerance 1e-9 m: both evaluate
the same closed-form kinematics in double precision (rounding gives
1e-15 m); a wrong axis, offset or coupler function shows at 1e-6 m or
more, and 1e-9 m is the accuracy OpenSim's assembler is asked for when it
solves the couplers' dependent coordinates (`assembly_accuracy`).

Bodies: OpenSim's AnalyzeTool with a BodyKinematics analysis on the
poses against `msk-model body-kinematics`, both `_pos_global.sto` files
(8 decimals, OpenSim's default output format). Positions per column in
metres; orientation as the angle between the two rotations rebuilt from
each file's body-fixed X-Y-Z angles (degrees), so that angle wrapping and
the gimbal singularity do not count. Tolerances 1e-8 m and 1e-7 degrees:
the rounding of two 8-decimal files (5e-9 each) and, for the rotation,
three rounded angles.
"""

from __future__ import annotations

import math
import os
import time

import numpy as np

from ..compare import column_rms, worst
from ..rows import Row, Timing
from ..runner import two_window
from ..setups import document
from ..sto import Table, read_table

MARKER_TOL = 1e-9
POSITION_TOL = 1e-8
ROTATION_TOL = 1e-7


def markers(ctx, spec) -> list[Row]:
    osim = ctx.osim()
    model, state = ctx.osim_model()
    row = Row(ctx.name, ctx.model_label, "kinematics", "marker positions (m)",
              tolerance=MARKER_TOL, tolerance_kind="m, RMS per coordinate axis",
              tolerance_source="strict (see tools/conformance/conformance/stages/kinematics.py)")
    if model.getMarkerSet().getSize() == 0:
        return []
    poses = ctx.poses(spec)
    with ctx.side("OpenSim"):
        coords = list(model.getCoordinateSet())
        marks = list(model.getMarkerSet())

        long_q = read_table(poses.long).data
        t0 = time.process_time()
        for i in range(poses.long_frames):
            for c, v in zip(coords, long_q[i]):
                c.setValue(state, float(v), False)
            model.realizePosition(state)
            for m in marks:
                m.getLocationInGround(state)
        per = (time.process_time() - t0) / poses.long_frames
    row.osim = Timing(startup_s=ctx.osim_load_s, per_frame_ms=1e3 * per, frames=poses.frames,
                      method="Python API loop (setValue, realizePosition, getLocationInGround); start-up = load + initSystem")
    out = ctx.path("msk", "markers.trc")
    timing_out = ctx.path("msk", "markers_timing.trc")

    def markers_run(motion, target, log=None):
        return lambda: ctx.msk.run("msk-model", ["markers", "--model", ctx.model_path,
                                                 "--coordinates", motion, "--out", target], log=log)
    with ctx.side("msk"):
        markers_run(poses.motion, out, "markers.log")()
        row.msk = two_window(markers_run(poses.long, timing_out), poses.long_frames,
                             markers_run(poses.short, timing_out), poses.short_frames, repeats=3)
        mine = read_table(out)
    rms = column_rms(mine, poses.markers)
    w = worst(rms)
    row.frames = poses.frames
    row.worst_rms, row.worst_column = w.rms, w.label
    missing = [l for l in poses.markers.labels if not mine.has(l)]
    row.judge(spec.get("known_difference"))
    if missing:
        row.status, row.reason = "FAIL", f"{len(missing)} marker columns missing in msk's file"
    return [row]


def _rotation(angles_deg: np.ndarray) -> np.ndarray:
    a, b, c = np.radians(angles_deg)
    rx = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
    ry = np.array([[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]])
    rz = np.array([[math.cos(c), -math.sin(c), 0], [math.sin(c), math.cos(c), 0], [0, 0, 1]])
    return rx @ ry @ rz


def analyze_setup(name: str, model: str, motion: str, results: str, analysis_xml: str) -> str:
    return document(f"""<AnalyzeTool name="{name}">
  <model_file>{model}</model_file>
  <replace_force_set>false</replace_force_set>
  <force_set_files />
  <results_directory>{results}</results_directory>
  <output_precision>8</output_precision>
  <initial_time>-1e6</initial_time>
  <final_time>1e6</final_time>
  <solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>
  <AnalysisSet name="Analyses"><objects>
{analysis_xml}
  </objects><groups /></AnalysisSet>
  <ControllerSet name="Controllers"><objects /><groups /></ControllerSet>
  <external_loads_file />
  <states_file />
  <coordinates_file>{motion}</coordinates_file>
  <speeds_file />
  <lowpass_cutoff_frequency_for_coordinates>-1</lowpass_cutoff_frequency_for_coordinates>
</AnalyzeTool>""")


BODY_KINEMATICS = """    <BodyKinematics name="BodyKinematics">
      <on>true</on><start_time>-1e6</start_time><end_time>1e6</end_time>
      <step_interval>1</step_interval><in_degrees>true</in_degrees>
      <bodies>all</bodies>
      <express_results_in_body_local_frame>false</express_results_in_body_local_frame>
    </BodyKinematics>"""


def bodies(ctx, spec) -> list[Row]:
    from .. import osimtools
    model, _ = ctx.osim_model()
    poses = ctx.poses(spec)
    rows = [
        Row(ctx.name, ctx.model_label, "kinematics", "body mass-centre positions (m)",
            tolerance=POSITION_TOL, tolerance_kind="m, RMS per coordinate axis",
            tolerance_source="rounding of two 8-decimal files"),
        Row(ctx.name, ctx.model_label, "kinematics", "body orientations (deg)",
            tolerance=ROTATION_TOL, tolerance_kind="deg, RMS of the angle between rotations",
            tolerance_source="rounding of two 8-decimal files"),
    ]
    name = "conformance"

    def make_setup(tag, motion):
        res = ctx.folder("osim", f"bodies_{tag}")
        setup = ctx.path("osim", f"bodies_{tag}.xml")
        with open(setup, "w") as f:
            f.write(analyze_setup(name, ctx.model_path, motion, res, BODY_KINEMATICS))
        return setup, res
    from_api = False
    try:
        with ctx.side("OpenSim"):
            timing, res = osim_analysis(ctx, poses, make_setup)
            theirs = read_table(os.path.join(res, f"{name}_BodyKinematics_pos_global.sto"))
    except Exception as e:
        # BodyKinematics realizes accelerations by forward dynamics, which
        # fails at some random poses (singular mass matrix): positions then
        # come from the API directly, as the analysis computes them.
        theirs, timing = _api_bodies(ctx, poses)
        from_api = True
        timing.method += f"; AnalyzeTool's BodyKinematics failed ({str(e)[:120]})"
    note = ""
    if model.getConstraintSet().getSize() > 0 and not from_api:
        # AnalyzeTool projects each frame's coordinates onto the model's
        # constraints (to its own tolerance) before the analyses see them,
        # so its file is not the exact pose msk is given: compare with
        # OpenSim's API at the exact pose, and report how far the file is.
        api, _ = _api_bodies(ctx, poses)
        labels = [l for l in theirs.labels if l[-2:] in ("_X", "_Y", "_Z")]
        off = worst(column_rms(theirs, api, labels))
        if off:
            note = (f"compared with OpenSim's API at the exact poses; OpenSim's AnalyzeTool "
                    f"BodyKinematics file is {off.rms:.2g} m RMS ({off.label}) from them, because "
                    f"AnalyzeTool projects the coordinates onto the model's constraints")
        theirs = api
    mdir, tdir = ctx.folder("msk", "bodies"), ctx.folder("msk", "bodies_timing")

    def bodies_run(motion, folder, log=None):
        return lambda: ctx.msk.run("msk-model", ["body-kinematics", "--model", ctx.model_path,
                                                 "--coordinates", motion, "--out-dir", folder,
                                                 "--prefix", name], log=log)
    with ctx.side("msk"):
        bodies_run(poses.motion, mdir, "bodies.log")()
        mtiming = two_window(bodies_run(poses.long, tdir), poses.long_frames,
                             bodies_run(poses.short, tdir), poses.short_frames, repeats=3)
        mine = read_table(os.path.join(mdir, f"{name}_BodyKinematics_pos_global.sto"))
    for r in rows:
        r.osim, r.msk, r.frames = timing, mtiming, poses.frames
    pos_labels = [l for l in theirs.labels if l[-2:] in ("_X", "_Y", "_Z")]
    w = worst(column_rms(mine, theirs, pos_labels))
    rows[0].worst_rms, rows[0].worst_column = (w.rms, w.label) if w else (math.nan, "no shared columns")
    body_names = sorted({l[:-3] for l in theirs.labels if l.endswith("_Ox")})
    worst_rot, worst_body = 0.0, ""
    for b in body_names:
        cols = [f"{b}_O{a}" for a in "xyz"]
        if not all(mine.has(c) for c in cols):
            worst_rot, worst_body = math.nan, f"{b} (missing in msk)"
            break
        n = min(len(mine.time), len(theirs.time))
        sq = 0.0
        for i in range(n):
            ra = _rotation(np.array([theirs.column(c)[i] for c in cols]))
            rb = _rotation(np.array([mine.column(c)[i] for c in cols]))
            # |Ra - Rb|_F = 2 sqrt(2) sin(angle / 2): exact for small angles, unlike acos.
            chord = np.linalg.norm(ra - rb) / (2.0 * math.sqrt(2.0))
            ang = math.degrees(2.0 * math.asin(min(1.0, chord)))
            sq += ang * ang
        rms = math.sqrt(sq / max(n - 1, 1))
        if rms > worst_rot:
            worst_rot, worst_body = rms, b
    rows[1].worst_rms, rows[1].worst_column = worst_rot, worst_body
    for r in rows:
        r.judge(spec.get("known_difference"))
        if note and not r.reason:
            r.reason = note
    return rows


def _api_bodies(ctx, poses) -> tuple[Table, Timing]:
    """BodyKinematics' positions (mass centres, body-fixed XYZ angles in degrees) via the API."""
    model, state = ctx.osim_model()
    coords = list(model.getCoordinateSet())
    bodies = list(model.getBodySet())
    labels = [f"{b.getName()}_{s}" for b in bodies for s in ("X", "Y", "Z", "Ox", "Oy", "Oz")]
    data = np.zeros((poses.frames, len(labels)))
    t0 = time.process_time()
    for i in range(poses.frames):
        for c, v in zip(coords, poses.table.data[i]):
            c.setValue(state, float(v), False)
        model.realizePosition(state)
        for k, b in enumerate(bodies):
            p = b.findStationLocationInGround(state, b.getMassCenter())
            a = b.getTransformInGround(state).R().convertRotationToBodyFixedXYZ()
            data[i, 6 * k:6 * k + 6] = [p.get(0), p.get(1), p.get(2)] + \
                [math.degrees(a.get(j)) for j in range(3)]
    per = (time.process_time() - t0) / poses.frames
    return (Table(labels, poses.table.time.copy(), data),
            Timing(startup_s=ctx.osim_load_s, per_frame_ms=1e3 * per, frames=poses.frames,
                   method="Python API loop"))


def osim_analysis(ctx, poses, make_setup) -> tuple[Timing, str]:
    """Run an OpenSim analysis on the poses; its timing and the full run's results folder.

    `make_setup(tag, motion)` writes a setup and returns (setup, results
    folder). The full (20 poses) and short (6) runs give the cost when
    their difference is resolved (0.3 s or more); otherwise a run on the
    repeated poses, long enough to take about a second, replaces the full
    one for the timing.
    """
    full, full_res = make_setup("full", poses.motion)
    short, _ = make_setup("short", poses.short)
    t_full, t_short = _timed_tool("analyze", full), _timed_tool("analyze", short)
    n, k = poses.frames, poses.short_frames
    frames, t_n = n, t_full
    if t_full - t_short < 0.3:
        est = max(t_full - t_short, 1e-4) / (n - k)
        frames = int(min(poses.long_frames, max(n, 1.0 / est)))
        if frames > n:
            t_n = _timed_tool("analyze", make_setup(f"timing{frames}", poses.tiled(ctx, frames))[0])
        else:
            frames = n
    timing = two_window(lambda: t_n, frames, lambda: t_short, k)
    return timing, full_res


def _timed_tool(kind: str, setup: str) -> float:
    from .. import osimtools
    t0 = time.process_time()
    osimtools.run_tool(kind, setup)
    return time.process_time() - t0
