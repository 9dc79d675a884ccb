"""Inverse dynamics, static optimization, joint reactions and residual reduction from setups.

ID: OpenSim's InverseDynamicsTool against `msk-id --setup`; SO: AnalyzeTool
with its StaticOptimization against `msk-so --setup` (activations and
forces, two rows); JRA: AnalyzeTool with its JointReaction against
`msk-jra --setup`; RRA: OpenSim's RRATool against `msk-rra --setup`
(tracking errors, residual actuator forces, adjusted mass centre; no
short run: RRA needs more than one control interval). Both sides read the same relocated setup (see
`common.py`); a stage's `set` may point an input at an earlier stage's
OpenSim output (`coordinates_file = "@ik.motion"`, `forces_file =
"@so.force"`), so that each stage is fed what OpenSim's previous stage
produced. Each run's outputs are registered as `<label>.<output>`.
"""

from __future__ import annotations

import glob
import os

from ..context import SideError
from .common import ToolRun, count_rows, sto_name


def _analysis_name(tool, cls: str) -> str:
    el = tool.find(f".//{cls}")
    return el.get("name", cls) if el is not None else cls


def inverse_dynamics(ctx, spec) -> list:
    run = ToolRun(ctx, spec, "id")
    out_name = sto_name(os.path.basename((run.tool.findtext("output_gen_force_file") or "inverse_dynamics.sto").strip()))
    theirs = os.path.join(run.osim_dir, out_name)
    run.run_osim("id", lambda: count_rows(theirs))
    mine = os.path.join(run.msk_dir, out_name)
    run.run_msk("msk-id", ["--setup", run.msk_setup, "--out", mine],
                ["--setup", run.msk_short, "--out", os.path.join(run.msk_short_dir, out_name)])
    ctx.produced[f"{run.label}.forces"] = theirs
    return [run.row("generalized forces (N, N m)", theirs, mine, spec["tolerance"],
                    spec.get("tolerance_kind", "N or N m, RMS per column"),
                    spec.get("tolerance_source", ""), spec.get("standard"),
                    known=spec.get("known_difference"))]


def _find(folder: str, suffix: str) -> str:
    hits = sorted(glob.glob(os.path.join(folder, f"*{suffix}")))
    if not hits:
        raise SideError("msk" if "/msk/" in folder else "OpenSim", f"no *{suffix} in {folder}")
    return hits[0]


def static_optimization(ctx, spec) -> list:
    run = ToolRun(ctx, spec, "so")
    analysis = _analysis_name(run.tool, "StaticOptimization")
    base = f"{run.name}_{analysis}"
    theirs_act = os.path.join(run.osim_dir, f"{base}_activation.sto")
    theirs_force = os.path.join(run.osim_dir, f"{base}_force.sto")
    # A model OpenSim 4.6 refuses to load (arm26: Thelen muscles with
    # minimum_activation 0, which OpenSim's own test file still has) is
    # compared with OpenSim's stored standard, saying why.
    refused = ""
    try:
        run.run_osim("analyze", lambda: count_rows(theirs_act))
    except SideError as e:
        if e.side != "OpenSim" or not spec.get("standard_activation"):
            raise
        refused = (f"OpenSim 4.6 refuses this model ({str(e)[len('OpenSim: '):][:240]}); msk against "
                   f"OpenSim's stored standard instead, with its tolerance")
        theirs_act = ctx.resolve(spec["standard_activation"])
        theirs_force = ctx.resolve(spec["standard_force"])
        run.frames = count_rows(theirs_act)
        run.osim_timing = None
    # `msk_flags`: e.g. --match-ipopt, where OpenSim's stored tolerance was set
    # on IPOPT's stopping point rather than on the optimum.
    extra = [str(a) for a in spec.get("msk_flags", [])]
    run.run_msk("msk-so", ["--setup", run.msk_setup, "--out-dir", run.msk_dir, *extra],
                ["--setup", run.msk_short, "--out-dir", run.msk_short_dir, *extra],
                repeats=int(spec.get("msk_repeats", 3)))
    ctx.produced[f"{run.label}.force"] = theirs_force
    ctx.produced[f"{run.label}.activation"] = theirs_act
    mine_act = os.path.join(run.msk_dir, f"{base}_activation.sto")
    mine_force = os.path.join(run.msk_dir, f"{base}_force.sto")
    if not os.path.exists(mine_act):
        mine_act = _find(run.msk_dir, "_activation.sto")
        mine_force = _find(run.msk_dir, "_force.sto")
    rows = [
        run.row("activations", theirs_act, mine_act, spec.get("tolerance", 0.025),
                "activation, RMS per actuator", spec.get("tolerance_source", ""),
                spec.get("standard_activation"), known=spec.get("known_difference")),
        run.row("forces (N, N m)", theirs_force, mine_force, spec.get("force_tolerance", 4.0),
                "N or N m, RMS per column", spec.get("force_tolerance_source", spec.get("tolerance_source", "")),
                spec.get("standard_force"), known=spec.get("known_difference_force")),
    ]
    if refused:
        for r in rows:
            r.reason = refused + (f"; {r.reason}" if r.reason else "")
        return rows
    lower = lower_cost(theirs_act, mine_act)
    for r in rows:
        if r.status == "FAIL" and lower:
            r.status, r.reason = "difference", lower
        elif lower and not r.reason:
            r.reason = lower
    return rows


def lower_cost(theirs_path: str, mine_path: str) -> str:
    """A reason when msk's SO cost (the sum of squared activations and
    controls, OpenSim's p = 2 objective) is at most OpenSim's in every
    frame: msk then reports the optimum where OpenSim's IPOPT stopped
    short of it; else ""."""
    from ..sto import read_table
    a, b = read_table(theirs_path), read_table(mine_path)
    cols = [l for l in a.labels if b.has(l)]
    if not cols or len(cols) != len(a.labels) or len(a.time) != len(b.time):
        return ""
    ca = (a.data[:, [a.labels.index(c) for c in cols]] ** 2).sum(axis=1)
    cb = (b.data[:, [b.labels.index(c) for c in cols]] ** 2).sum(axis=1)
    # 1e-6 relative: the costs come from the files' printed activations.
    if any(y > x * (1 + 1e-6) for x, y in zip(ca, cb)):
        return ""
    gap = max((x - y) / x for x, y in zip(ca, cb) if x > 0)
    return (f"msk's cost is at most OpenSim's in every frame, to the files' rounding (OpenSim's up to {100 * gap:.2g} % "
            f"higher): msk reports the optimum, OpenSim where its IPOPT stopped")


def joint_reaction(ctx, spec) -> list:
    run = ToolRun(ctx, spec, "jra")
    analysis = _analysis_name(run.tool, "JointReaction")
    name = f"{run.name}_{analysis}_ReactionLoads.sto"
    theirs = os.path.join(run.osim_dir, name)
    run.run_osim("analyze", lambda: count_rows(theirs))
    run.run_msk("msk-jra", ["--setup", run.msk_setup, "--results-dir", run.msk_dir],
                ["--setup", run.msk_short, "--results-dir", run.msk_short_dir])
    mine = os.path.join(run.msk_dir, name)
    if not os.path.exists(mine):
        mine = _find(run.msk_dir, "_ReactionLoads.sto")
    ctx.produced[f"{run.label}.reactions"] = theirs
    row = run.row("reaction loads (N, N m, m)", theirs, mine, spec.get("tolerance", 1e-5),
                  spec.get("tolerance_kind", "N, N m or m, RMS per column"),
                  spec.get("tolerance_source", ""), spec.get("standard"),
                  known=spec.get("known_difference"))
    if row.worst_column and row.worst_rms is not None and os.path.exists(theirs):
        from ..sto import read_table
        t = read_table(theirs)
        if t.has(row.worst_column):
            peak = float(abs(t.column(row.worst_column)).max())
            if peak > 0:
                size = f"the worst column's RMS is {row.worst_rms / peak:.1g} of its largest value ({peak:.4g})"
                row.reason = f"{row.reason} ({size})" if row.reason else size
    return [row]


def muscle_analysis(ctx, spec) -> list:
    """AnalyzeTool's MuscleAnalysis from a setup against `msk-model muscle-analysis --setup`.

    `quantities` names the files compared (e.g. ["Length"], ["FiberLength"]);
    OpenSim names them `<tool>_<analysis>_<quantity>.sto` (an unnamed
    analysis gives a double underscore). A `standard` with component-output
    labels (`/forceset/<muscle>|length`) is matched by muscle name.
    """
    run = ToolRun(ctx, spec, "ma")
    el = run.tool.find(".//MuscleAnalysis")
    analysis = el.get("name", "") if el is not None else "MuscleAnalysis"
    quantities = spec.get("quantities", ["Length"])
    theirs = {q: os.path.join(run.osim_dir, f"{run.name}_{analysis}_{q}.sto") for q in quantities}
    run.run_osim("analyze", lambda: count_rows(theirs[quantities[0]]))
    run.run_msk("msk-model", ["muscle-analysis", "--setup", run.msk_setup, "--out-dir", run.msk_dir],
                ["muscle-analysis", "--setup", run.msk_short, "--out-dir", run.msk_short_dir])
    rows = []
    for q in quantities:
        mine = os.path.join(run.msk_dir, os.path.basename(theirs[q]))
        renamed = None
        if not os.path.exists(mine):
            hits = sorted(glob.glob(os.path.join(run.msk_dir, f"*_{q}.sto")))
            if hits:
                renamed, mine = os.path.basename(hits[0]), hits[0]
        standard = spec.get("standard") if q == quantities[0] else None
        r = run.row(f"{q} (m)" if "Length" in q else q, theirs[q], mine, spec.get("tolerance", 1e-6),
                    spec.get("tolerance_kind", "m, RMS per muscle"), spec.get("tolerance_source", ""),
                    None, known=spec.get("known_difference"))
        if standard and os.path.exists(mine):
            from ..compare import column_rms, worst
            from ..sto import read_table
            std = read_table(ctx.resolve(standard))
            std.labels = [l.split("|")[0].rsplit("/", 1)[-1] if "|" in l else l for l in std.labels]
            ws = worst(column_rms(read_table(mine), std))
            wo = worst(column_rms(read_table(theirs[q]), std))
            r.details["vs_standard"] = {"msk": [ws.rms, ws.label] if ws else None,
                                        "opensim": [wo.rms, wo.label] if wo else None}
        if renamed:
            r.reason = (r.reason + "; " if r.reason else "") + \
                f"msk names the file {renamed}, OpenSim {os.path.basename(theirs[q])}"
        rows.append(r)
    return rows


def _mass_centre(osim_path: str, body: str):
    import xml.etree.ElementTree as ET
    for b in ET.parse(osim_path).getroot().iter("Body"):
        if b.get("name") == body:
            return [float(x) for x in (b.findtext("mass_center") or "").split()]
    raise SideError("msk" if "/msk/" in osim_path else "OpenSim", f"no body {body!r} in {osim_path}")


def residual_reduction(ctx, spec) -> list:
    from ..rows import Row
    run = ToolRun(ctx, spec, "rra")
    perr = f"{run.name}_pErr.sto"
    force = f"{run.name}_Actuation_force.sto"
    theirs_perr = os.path.join(run.osim_dir, perr)
    run.run_osim("rra", lambda: count_rows(theirs_perr))
    run.run_msk("msk-rra", ["--setup", run.msk_setup], None, repeats=int(spec.get("msk_repeats", 3)))
    residuals = ["FX", "FY", "FZ", "MX", "MY", "MZ"]
    rows = [
        run.row("tracking errors pErr (rad, m)", theirs_perr, os.path.join(run.msk_dir, perr),
                spec.get("tolerance", 0.0017453292519943296), "rad or m, RMS per coordinate",
                spec.get("tolerance_source", ""), known=spec.get("known_difference")),
        run.row("residual forces and moments (N, N m)", os.path.join(run.osim_dir, force),
                os.path.join(run.msk_dir, force), spec.get("force_tolerance", 0.12),
                "N or N m, RMS per residual actuator", spec.get("force_tolerance_source", ""),
                labels=residuals, known=spec.get("known_difference")),
    ]
    body = spec.get("adjusted_body")
    if body:
        name = os.path.basename((run.tool.findtext("output_model_file") or "adjusted_model.osim").strip())
        a = _mass_centre(os.path.join(run.osim_dir, name), body)
        b = _mass_centre(os.path.join(run.msk_dir, name), body)
        r = Row(ctx.name, ctx.model_label, run.label, f"adjusted {body} mass centre (m)",
                tolerance=spec.get("com_tolerance", 1e-3), tolerance_kind="m, largest component",
                tolerance_source=spec.get("com_tolerance_source", ""))
        r.osim, r.msk = run.osim_timing, run.msk_timing
        r.frames = 1
        r.worst_rms = max(abs(x - y) for x, y in zip(a, b))
        r.worst_column = "xyz"[max(range(3), key=lambda i: abs(a[i] - b[i]))]
        r.details = {"opensim": a, "msk": b}
        rows.append(r.judge())
    return rows
