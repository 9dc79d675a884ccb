"""Inverse kinematics from a setup: OpenSim's InverseKinematicsTool against `msk-ik --setup`.

Compares every coordinate column of the two output motions (degrees for
rotational coordinates, metres for translations, as both write them).
Registers OpenSim's motion as `<label>.motion` for later stages.
"""

from __future__ import annotations

import os

from .common import ToolRun, count_rows


def run(ctx, spec) -> list:
    r = ToolRun(ctx, spec, "ik")
    out_el = r.tool.find("output_motion_file")
    out_name = os.path.basename(out_el.text.strip()) if out_el is not None and out_el.text else "ik.mot"
    theirs = os.path.join(r.osim_dir, out_name)
    r.run_osim("ik", lambda: count_rows(theirs))
    mine = os.path.join(r.msk_dir, out_name)
    r.run_msk("msk-ik", ["--setup", r.msk_setup, "--out", mine, "--results-dir", r.msk_dir],
              ["--setup", r.msk_short, "--out", os.path.join(r.msk_short_dir, out_name),
               "--results-dir", r.msk_short_dir])
    ctx.produced[f"{r.label}.motion"] = theirs
    row = r.row("coordinates (deg, m)", theirs, mine, spec.get("tolerance", 0.2),
                "deg or m, RMS per coordinate",
                spec.get("tolerance_source", "opensim-core Applications/IK/test/testIK.cpp"),
                spec.get("standard"), known=spec.get("known_difference"))
    if row.status == "FAIL":
        lower = lower_objective(
            [os.path.join(r.osim_dir, n) for n in os.listdir(r.osim_dir) if n.endswith("_marker_errors.sto")],
            [os.path.join(r.msk_dir, n) for n in os.listdir(r.msk_dir) if n.endswith("_marker_errors.sto")])
        if lower:
            row.status, row.reason = "difference", lower
    return [row]


def lower_objective(theirs: list[str], mine: list[str]) -> str:
    """A reason when msk's total squared marker error is at most OpenSim's in
    every frame: the coordinates then differ where the objective is flat and
    OpenSim's solver stopped above its minimum; else ""."""
    from ..sto import read_table
    if len(theirs) != 1 or len(mine) != 1:
        return ""
    a, b = read_table(theirs[0]), read_table(mine[0])
    key = "total_squared_error"
    if not (a.has(key) and b.has(key)) or len(a.time) != len(b.time):
        return ""
    ea, eb = a.column(key), b.column(key)
    if any(y > x * (1 + 1e-9) + 1e-15 for x, y in zip(ea, eb)):
        return ""
    gap = max((x - y) / x for x, y in zip(ea, eb) if x > 0)
    return (f"msk's total squared marker error is at most OpenSim's in every frame (OpenSim's up to "
            f"{100 * gap:.1f} % higher): the coordinates differ along directions the markers "
            f"barely determine, where OpenSim's IK stops at its accuracy above the minimum")
