"""Every `.osim` msk writes must load in OpenSim 4.6 (`Model(path).initSystem()`).

`check(ctx, stage, path)` is one row per written model: pass when OpenSim
builds the system, FAIL with OpenSim's message otherwise. The `loads`
stage runs an msk command that writes models (`run`: binary and
arguments, `{out}` replaced by the stage's folder, `ref:`/`repo:` paths
resolved) and checks every model it names (`models`, relative to `{out}`).
"""

from __future__ import annotations

import os
import time

from ..rows import Row, Timing


def check(ctx, stage: str, path: str, what: str) -> Row:
    osim = ctx.osim()
    r = Row(ctx.name, ctx.model_label, stage, f"loads in OpenSim 4.6: {what}",
            tolerance_kind="Model(path).initSystem() succeeds",
            tolerance_source="issue 18, defect 8")
    if not os.path.exists(path):
        r.status, r.reason = "FAIL", f"msk wrote no {os.path.basename(path)}"
        return r
    t0 = time.process_time()
    try:
        m = osim.Model(path)
        m.initSystem()
        r.status = "pass"
    except Exception as e:
        r.status = "FAIL"
        r.reason = "OpenSim: " + " ".join(str(e).split())[:300]
    r.osim = Timing(startup_s=time.process_time() - t0, method="Model + initSystem")
    r.frames = 1
    return r


def run(ctx, spec) -> list[Row]:
    label = spec.get("label", "loads")
    out = ctx.folder("msk", label)

    def arg(a: str) -> str:
        a = a.replace("{out}", out)
        return ctx.resolve(a) if a.startswith(("ref:", "repo:", "@")) else a

    cmd = [arg(a) for a in spec["run"]]
    with ctx.side("msk"):
        t = ctx.msk.run(cmd[0], cmd[1:], log=f"{label}.log")
    rows = []
    for m in spec["models"]:
        r = check(ctx, label, os.path.join(out, m), f"{cmd[0]} {cmd[1] if len(cmd) > 1 else ''} -> {m}")
        r.msk = Timing(startup_s=t, method="whole run")
        rows.append(r)
    return rows
