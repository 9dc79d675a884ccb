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
    return [r.row("coordinates (deg, m)", theirs, mine, spec.get("tolerance", 0.2),
                  "deg or m, RMS per coordinate",
                  spec.get("tolerance_source", "opensim-core Applications/IK/test/testIK.cpp"),
                  spec.get("standard"), known=spec.get("known_difference"))]
