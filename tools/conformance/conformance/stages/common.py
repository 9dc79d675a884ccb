"""What the tool stages share: relocated setups, the short timing window, rows.

A tool stage runs OpenSim's tool and the msk binary on copies of one setup
(`setups.relocate`: same inputs, outputs in `osim/<label>/` and
`msk/<label>/`), once over the setup's window and once over its first
frame (the timings' short run), and compares each output file named in
the stage's `compare` list. `spec` keys: `setup` (path), `label`, `window`
[t0, t1], `set` {element: text} (e.g. `coordinates_file = "@ik.motion"`),
`tolerance`, `tolerance_kind`, `tolerance_source`, `standard` (OpenSim's
stored result: its RMS against msk and against OpenSim run now are
reported beside the row), `known_difference`.
"""

from __future__ import annotations

import math
import os
import time

from ..compare import column_rms, worst
from ..rows import Row
from ..runner import resolution, two_window
from ..setups import read_tool, relocate, window_of
from ..sto import read_table


def input_times(tool_xml, setup_path: str) -> list[float]:
    """Times of the tool's main input (coordinates, states or markers)."""
    for tag in ("coordinates_file", "states_file", "marker_file"):
        el = tool_xml.find(tag)
        if el is not None and el.text and el.text.strip() and el.text.strip() != "Unassigned":
            path = el.text.strip()
            if not os.path.isabs(path):
                path = os.path.join(os.path.dirname(setup_path), path)
            try:
                return list(read_table(path).time)
            except Exception:
                return []
    return []


class ToolRun:
    """One tool stage's setups and outputs for both sides."""

    def __init__(self, ctx, spec: dict, default_label: str):
        self.ctx = ctx
        self.spec = spec
        self.label = spec.get("label", default_label)
        if "setup" in spec:
            src = ctx.resolve(spec["setup"])
        else:
            from . import synth
            src = synth.make(ctx, spec, spec["kind"])
        overrides = {k: (ctx.resolve(v) if isinstance(v, str) and (v.startswith("@") or v.startswith("ref:") or v.startswith("repo:")) else str(v))
                     for k, v in spec.get("set", {}).items()}
        window = tuple(spec["window"]) if "window" in spec else None
        self.osim_dir = ctx.folder("osim", self.label)
        self.msk_dir = ctx.folder("msk", self.label)
        self.osim_setup = ctx.path("osim", f"{self.label}.xml")
        self.msk_setup = ctx.path("msk", f"{self.label}.xml")
        tool = relocate(src, self.osim_setup, self.osim_dir, window, overrides)
        relocate(src, self.msk_setup, self.msk_dir, window, overrides)
        self.tool = read_tool(self.osim_setup)
        self.name = tool.get("name", "")
        self.window = window_of(self.tool)
        times = input_times(self.tool, self.osim_setup)
        first = None
        if times:
            lo = self.window[0] if self.window else -math.inf
            after = [t for t in times if t >= lo - 1e-9]
            first = after[0] if after else times[0]
        self.short_window = (first, first) if first is not None else None
        self.osim_short_dir = ctx.folder("osim", f"{self.label}_short")
        self.msk_short_dir = ctx.folder("msk", f"{self.label}_short")
        self.osim_short = ctx.path("osim", f"{self.label}_short.xml")
        self.msk_short = ctx.path("msk", f"{self.label}_short.xml")
        if self.short_window:
            relocate(src, self.osim_short, self.osim_short_dir, self.short_window, overrides)
            relocate(src, self.msk_short, self.msk_short_dir, self.short_window, overrides)

    def run_osim(self, kind: str, frames_of) -> None:
        """Run OpenSim's tool (full and short); `frames_of()` counts the full run's frames."""
        from .. import osimtools
        ctx = self.ctx

        def full():
            t0 = time.process_time()
            osimtools.run_tool(kind, self.osim_setup)
            return time.process_time() - t0

        def short():
            t0 = time.process_time()
            osimtools.run_tool(kind, self.osim_short)
            return time.process_time() - t0

        with ctx.side("OpenSim"):
            t_full = full()
            self.frames = frames_of()
            t_short = short() if self.short_window else None
            # One run each leaves OpenSim's start-up noise in the difference;
            # where that hides the frames' cost, take the fastest of three.
            if t_short is not None and t_full - t_short < resolution(t_short):
                t_full = min(t_full, full(), full())
                t_short = min(t_short, short(), short())
        self.osim_timing = two_window(lambda: t_full, self.frames,
                                      (lambda: t_short) if t_short is not None else None, 1)

    def run_msk(self, binary: str, full_args: list[str], short_args: list[str] | None,
                repeats: int = 3) -> None:
        ctx = self.ctx
        with ctx.side("msk"):
            self.msk_timing = two_window(
                lambda: ctx.msk.run(binary, full_args, log=f"{self.label}.log"), self.frames,
                (lambda: ctx.msk.run(binary, short_args, log=f"{self.label}_short.log"))
                if short_args and self.short_window else None, 1, repeats=repeats)

    def row(self, quantity: str, theirs: str, mine: str, tolerance: float, kind: str,
            source: str, standard: str | None = None, labels=None, known: str | None = None,
            stage: str | None = None) -> Row:
        ctx = self.ctx
        r = Row(ctx.name, ctx.model_label, stage or self.label, quantity, tolerance=tolerance,
                tolerance_kind=kind, tolerance_source=source)
        r.osim, r.msk = self.osim_timing, self.msk_timing
        if not os.path.exists(mine):
            r.status, r.reason = "FAIL", f"msk wrote no {os.path.basename(mine)}"
            return r
        t_theirs, t_mine = read_table(theirs), read_table(mine)
        r.frames = len(t_theirs.time)
        shared = [l for l in t_theirs.labels if t_mine.has(l)]
        rms = column_rms(t_mine, t_theirs, labels or shared)
        w = worst(rms)
        if w is None:
            r.status, r.reason = "FAIL", "no column in common with OpenSim's file"
            return r
        r.worst_rms, r.worst_column = w.rms, w.label
        missing = [l for l in t_theirs.labels if not t_mine.has(l)]
        extra = [l for l in t_mine.labels if not t_theirs.has(l)]
        r.details = {"columns_compared": len(rms), "missing_in_msk": missing[:30],
                     "extra_in_msk": extra[:30], "msk_rows": len(t_mine.time)}
        if len(t_mine.time) != len(t_theirs.time):
            r.details["rows"] = f"OpenSim {len(t_theirs.time)}, msk {len(t_mine.time)}"
        if standard:
            std = read_table(ctx.resolve(standard))
            ws = worst(column_rms(t_mine, std))
            wo = worst(column_rms(t_theirs, std))
            r.details["vs_standard"] = {
                "msk": [ws.rms, ws.label] if ws else None,
                "opensim": [wo.rms, wo.label] if wo else None,
            }
        r.judge(known)
        unmodelled = _unmodelled_record_columns(ctx, t_theirs, missing)
        if r.status == "pass" and missing and unmodelled:
            r.status = "difference"
            r.reason = unmodelled
        elif r.status == "pass" and missing:
            r.status = "FAIL"
            r.reason = f"{len(missing)} of OpenSim's columns missing in msk ({', '.join(missing[:4])})"
        elif r.status != "pass" and missing and not r.reason:
            r.reason = f"{len(missing)} of OpenSim's columns missing in msk ({', '.join(missing[:4])})"
        return r


def count_rows(path: str) -> int:
    return len(read_table(path).time)


def sto_name(name: str) -> str:
    """OpenSim appends `.sto` to output names without an extension."""
    return name if os.path.splitext(name)[1] else name + ".sto"


def _unmodelled_record_columns(ctx, theirs, missing: list[str]) -> str:
    """A reason when every missing column is a record of a force msk does not
    model (`msk-model inspect`'s "ignored" list) and is 0 throughout OpenSim's
    file; else "" (the missing columns are then a failure)."""
    import json
    if not missing:
        return ""
    path = ctx.path("msk", "inspect.json")
    if not os.path.exists(path):
        return ""
    with open(path) as f:
        ignored = {i.get("name", ""): i.get("class", "") for i in json.load(f).get("ignored", [])}
    owners = {}
    for label in missing:
        owner = next((n for n in ignored if n and label.startswith(n + ".")), None)
        if owner is None:
            return ""
        owners[owner] = ignored[owner]
    largest = max(float(abs(theirs.column(l)).max()) for l in missing)
    if largest != 0.0:
        return ""
    classes = sorted(set(owners.values()))
    return (f"{len(missing)} of OpenSim's columns are the records of {len(owners)} forces msk does "
            f"not model ({', '.join(classes)}; `msk-model inspect` lists them), all 0 in OpenSim's "
            f"file for this motion")
