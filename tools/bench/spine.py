#!/usr/bin/env python3
"""The 520-muscle spine trial benchmark (`make bench-spine`, issue 24).

Generates the trunk flexion trial (`msk-fixtures spine-trial`), runs every
stage as the release binary a user runs, timed whole (start-up and file
I/O included) and per frame (the frames counted in the file the run
writes), then each stage once more over its first frame alone (its
start-up: parse the 3.2 MB model, read the inputs, build what the stage
needs before the first frame), and OpenSim 4.6 on the same trial in the
same run (IK, ID, JRA whole; SO on 5 frames) when its Python is given.
Prints the table and writes it, with the machine's load, to --doc.

    spine.py --bin target/release --model M --work DIR [--opensim-python PY] [--doc docs/bench-spine.md]

Only the standard library; OpenSim runs in its own interpreter
(tools/bench/spine_opensim.py), one process per stage.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
NAME = "spine_flexion"
LUMBAR = ["L5_S1_IVDjnt", "L4_L5_IVDjnt", "L3_L4_IVDjnt", "L2_L3_IVDjnt", "L1_L2_IVDjnt", "T12_L1_IVDjnt"]
SCALE_MASS = 74.0  # the s01_setupScale.xml subject's mass (kg)
LOWPASS = 6.0
OPENSIM_SO_FRAMES = 5


def rows_of(path: Path) -> int:
    """Data rows of an OpenSim .sto/.mot (after `endheader`) or a .trc."""
    with open(path, errors="replace") as f:
        lines = f.read().splitlines()
    if path.suffix == ".trc":
        return sum(1 for ln in lines[5:] if ln.strip())
    for i, ln in enumerate(lines):
        if ln.strip().lower() == "endheader":
            return sum(1 for x in lines[i + 2:] if x.strip())
    raise ValueError(f"{path}: no endheader")


def timed(cmd: list[str], log: Path, env: dict | None = None) -> tuple[float, float]:
    """Wall and CPU (user + system) seconds of `cmd`; raises with the log's
    tail when it fails. CPU time is what a loaded machine does not inflate
    (the other sessions' processes take the cores, not this one's work)."""
    t0 = time.perf_counter()
    with open(log, "w") as f:
        p = subprocess.Popen(cmd, stdout=f, stderr=subprocess.STDOUT, env=env)
        _, status, usage = os.wait4(p.pid, 0)
    dt = time.perf_counter() - t0
    code = os.waitstatus_to_exitcode(status)
    if code != 0:
        tail = log.read_text(errors="replace")[-2000:]
        raise RuntimeError(f"{' '.join(cmd)} exited {code}:\n{tail}")
    return dt, usage.ru_utime + usage.ru_stime


class Bench:
    def __init__(self, a):
        self.bin = Path(a.bin).resolve()
        self.model = str(Path(a.model).resolve())
        self.w = Path(a.work).resolve()
        self.w.mkdir(parents=True, exist_ok=True)
        self.trial = self.w / "trial"
        self.rows: list[dict] = []
        self.notes: list[str] = []
        self.opensim_rows: list[dict] = []
        # One thread per process: per-frame figures are single-threaded
        # (the targets are), and CPU time then equals work done.
        self.env = dict(os.environ, RAYON_NUM_THREADS="1")

    def exe(self, name: str) -> str:
        return str(self.bin / name)

    def run(self, stage: str, cmd: list[str], output: Path | None, *, first_frame: list[str] | None = None,
            first_output: Path | None = None) -> dict:
        slug = "".join(ch if ch.isalnum() else "_" for ch in stage.lower())[:24]
        log = self.w / f"{slug}.log"
        row = {"stage": stage}
        try:
            row["whole_s"], row["whole_cpu"] = timed(cmd, log, self.env)
            row["frames"] = rows_of(output) if output else 1
            if first_frame is not None:
                row["startup_s"], row["startup_cpu"] = timed(first_frame, self.w / f"{slug}_first.log", self.env)
                row["startup_frames"] = rows_of(first_output) if first_output else 1
        except Exception as e:  # a failed stage is a row, not the end of the run
            row["error"] = str(e).splitlines()[0]
            print(e, file=sys.stderr)
        self.rows.append(row)
        print(json.dumps(row), flush=True)
        return row

    def stages(self):
        b, m, t, w = self.exe, self.model, self.trial, self.w
        trc = t / f"{NAME}_markers.trc"
        loads = t / f"{NAME}_loads.xml"
        ik = w / "ik.mot"
        first = ["--time", "0", "0"]
        self.run("model parse (msk-model inspect)", [b("msk-model"), "inspect", m], None)
        self.run("scale (mass only)", [b("msk-scale"), "--model", m, "--mass", str(SCALE_MASS), "--out", str(w / "scaled.osim")], None)
        self.run("IK", [b("msk-ik"), "--model", m, "--markers", str(trc), "--out", str(ik)], ik,
                 first_frame=[b("msk-ik"), "--model", m, "--markers", str(trc), *first, "--out", str(w / "ik1.mot")],
                 first_output=w / "ik1.mot")
        common = ["--model", m, "--coordinates", str(ik), "--external-loads", str(loads), "--lowpass", str(LOWPASS)]
        res = ["--actuators", str(t / f"{NAME}_residuals.xml")]
        self.run("ID", [b("msk-id"), *common, "--exclude", "Muscles", "--out", str(w / "id.sto")], w / "id.sto",
                 first_frame=[b("msk-id"), *common, "--exclude", "Muscles", *first, "--out", str(w / "id1.sto")],
                 first_output=w / "id1.sto")
        so = w / "so"
        force = so / "so_StaticOptimization_force.sto"
        self.run("SO", [b("msk-so"), *common, *res, "--allow-infeasible", "--prefix", "so", "--out-dir", str(so)], force,
                 first_frame=[b("msk-so"), *common, *res, "--allow-infeasible", *first, "--prefix", "so", "--out-dir", str(w / "so1")],
                 first_output=w / "so1" / "so_StaticOptimization_force.sto")
        scso_args = ["--joints", ",".join(LUMBAR), "--axes", "x,z", "--allow-infeasible"]
        self.run("SCSO (lumbar x, z)", [b("msk-scso"), *common, *res, *scso_args, "--prefix", "scso", "--out-dir", str(w / "scso")],
                 w / "scso" / "scso_StaticOptimization_force.sto",
                 first_frame=[b("msk-scso"), *common, *res, *scso_args, *first, "--prefix", "scso", "--out-dir", str(w / "scso1")],
                 first_output=w / "scso1" / "scso_StaticOptimization_force.sto")
        ma = [b("msk-model"), "muscle-analysis", "--model", m, "--coordinates", str(ik), "--lowpass", str(LOWPASS), "--no-moments"]
        length = "cyclistFullBodyMuscleActuated_MuscleAnalysis_Length.sto"
        self.run("MuscleAnalysis (520 muscles, no moment arms)", [*ma, "--out-dir", str(w / "ma")], w / "ma" / length,
                 first_frame=[*ma, *first, "--out-dir", str(w / "ma1")], first_output=w / "ma1" / length)
        self.run("SCSO without the SO reference solve", [b("msk-scso"), *common, *res, *scso_args, "--no-so-reference", "--prefix", "scso", "--out-dir", str(w / "scso_noref")],
                 w / "scso_noref" / "scso_StaticOptimization_force.sto",
                 first_frame=[b("msk-scso"), *common, *res, *scso_args, "--no-so-reference", *first, "--prefix", "scso", "--out-dir", str(w / "scso_noref1")],
                 first_output=w / "scso_noref1" / "scso_StaticOptimization_force.sto")
        jra = [b("msk-jra"), *common, *res, "--forces", str(force), "--joints", ",".join(LUMBAR), "--on", "child", "--in", "child"]
        self.run("JRA (every lumbar level)", [*jra, "--out", str(w / "jra.sto")], w / "jra.sto",
                 first_frame=[*jra, *first, "--out", str(w / "jra1.sto")], first_output=w / "jra1.sto")

    def opensim(self, py: str | None):
        if not py or not Path(py).exists():
            self.notes.append(f"OpenSim 4.6 skipped: no interpreter at {py!r} (pass OPENSIM_PYTHON=... to make bench-spine)")
            print(self.notes[-1])
            return
        out = self.w / "opensim"
        out.mkdir(exist_ok=True)
        for stage in ["ik", "id", "so", "jra"]:
            cmd = [py, str(HERE / "spine_opensim.py"), stage, "--model", self.model, "--trial", str(self.trial),
                   "--msk", str(self.w), "--out", str(out), "--so-frames", str(OPENSIM_SO_FRAMES), "--lowpass", str(LOWPASS)]
            log = out / f"{stage}.log"
            try:
                with open(log, "w") as f:
                    subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, cwd=out, check=True)
                res = json.loads(log.read_text().strip().splitlines()[-1])
            except Exception as e:
                res = {"error": f"{stage}: {e} (see {log})"}
            res["stage"] = stage
            print(json.dumps(res), flush=True)
            self.opensim_rows.append(res)


def uptime() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    except OSError:
        return "uptime unavailable"


TRIAL = ("IK", "ID", "SO", "JRA (every lumbar level)")
OPENSIM_KEY = {"IK": "ik", "ID": "id", "SO": "so", "JRA (every lumbar level)": "jra"}


def per_frame_after_startup(r: dict, key: str) -> float | None:
    """(whole - first frame alone) / (frames - 1), in ms; `key` is `s` (wall) or `cpu`."""
    first = r.get(f"startup_{key}")
    if first is None or r["frames"] < 2:
        return None
    whole = r["whole_s"] if key == "s" else r["whole_cpu"]
    return 1000 * (whole - first) / (r["frames"] - 1)


def table(b: Bench, load_before: str, load_after: str, generate_s: float) -> str:
    osim = {r["stage"]: r for r in b.opensim_rows}
    lines = [
        "| stage | frames | wall (s) | CPU (s) | wall ms/frame | first frame alone, wall / CPU (s) | CPU ms/frame after start-up"
        " | OpenSim 4.6 (s, frames) | ratio whole (wall) | ratio per frame (CPU) |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in b.rows:
        if "error" in r:
            lines.append(f"| {r['stage']} | | failed: {r['error']} | | | | | | | |")
            continue
        n, whole, cpu = r["frames"], r["whole_s"], r["whole_cpu"]
        first = f"{r['startup_s']:.3f} / {r['startup_cpu']:.3f}" if "startup_s" in r else ""
        after = per_frame_after_startup(r, "cpu")
        o = osim.get(OPENSIM_KEY.get(r["stage"], ""))
        ocell = rw = rf = ""
        if o and "error" not in o:
            ocell = f"{o['seconds']:.2f} s, {o['frames']}"
            # OpenSim's per-frame cost: its run less its start-up, over its frames.
            ofr = 1000 * max(o["seconds"] - o.get("startup", 0.0), 0.0) / o["frames"]
            if after:
                rf = f"{ofr / after:.0f}"
            if o["frames"] == n:
                rw = f"{o['seconds'] / whole:.1f}"
        elif o:
            ocell = f"failed: {o['error']}"
        lines.append(f"| {r['stage']} | {n} | {whole:.3f} | {cpu:.3f} | {1000 * whole / n:.3f} | {first} | "
                     f"{'' if after is None else f'{after:.3f}'} | {ocell} | {rw} | {rf} |")
    done = [r for r in b.rows if r["stage"] in TRIAL and "whole_s" in r]
    wall = sum(r["whole_s"] for r in done)
    cpu = sum(r["whole_cpu"] for r in done)
    shares = ", ".join(f"{r['stage'].split()[0]} {100 * r['whole_s'] / wall:.0f} %" for r in done)
    by = {r["stage"]: r for r in b.rows if "whole_s" in r}
    extra = [f"The whole trial (IK, ID, SO, JRA): {wall:.2f} s wall, {cpu:.2f} s CPU ({shares} of the wall time)."]
    so = by.get("SO")
    for name in ("SCSO (lumbar x, z)", "SCSO without the SO reference solve"):
        r = by.get(name)
        if so and r:
            a, c = per_frame_after_startup(r, "cpu"), per_frame_after_startup(so, "cpu")
            if a and c:
                extra.append(f"{name} / SO, CPU per frame after start-up: {a / c:.2f}.")
    targets = []
    def verdict(ok: bool) -> str:
        return "reached" if ok else "not reached"
    targets.append(f"1. Whole trial IK through JRA under 2 s wall: {wall:.2f} s wall, {cpu:.2f} s CPU, {verdict(wall < 2.0)}.")
    if so and per_frame_after_startup(so, "cpu"):
        v = per_frame_after_startup(so, "cpu")
        targets.append(f"2. SO under 1.5 ms per frame single-threaded, fill included: {v:.2f} ms CPU per frame after start-up, {verdict(v < 1.5)}.")
    sc = by.get("SCSO (lumbar x, z)")
    if so and sc and per_frame_after_startup(sc, "cpu"):
        v = per_frame_after_startup(sc, "cpu") / per_frame_after_startup(so, "cpu")
        targets.append(f"3. SCSO at most 1.2 times SO per frame (lumbar joints, x and z): {v:.2f}, {verdict(v <= 1.2)}.")
    ik, ma = by.get("IK"), by.get("MuscleAnalysis (520 muscles, no moment arms)")
    if ik and ma and per_frame_after_startup(ik, "cpu") and per_frame_after_startup(ma, "cpu"):
        a, m = per_frame_after_startup(ik, "cpu"), per_frame_after_startup(ma, "cpu")
        targets.append(f"4. IK under 1 ms per frame: {a:.2f} ms, {verdict(a < 1.0)}; MuscleAnalysis of 520 muscles under 1 ms per frame:"
                       f" {m:.2f} ms, {verdict(m < 1.0)}.")
    starts = [f"{r['stage'].split(' (')[0]} {100 * r['startup_cpu'] / r['whole_cpu']:.0f} %" for r in b.rows
              if "startup_cpu" in r and r.get("whole_cpu")]
    targets.append("5. Start-up (first frame alone) as a share of the whole run's CPU time here: " + ", ".join(starts)
                   + " (the gait cases' ratios to OpenSim are `make bench-pipeline`'s).")
    text = [
        "# The 520-muscle spine trial benchmark",
        "",
        "Written by `make bench-spine` (tools/bench/spine.py); do not edit by hand.",
        "",
        f"Model: `{Path(b.model).name}` (520 muscles, 117 unlocked coordinates). Trial: `msk-fixtures spine-trial`"
        f" ({NAME}: 300 frames at 100 Hz, trunk flexion-extension, 1 mm marker noise, feet and hand loads;"
        f" generated in {generate_s:.2f} s; see tools/fixtures/src/spine.rs).",
        f"Machine: {os.cpu_count()} cores, {platform.machine()}. Load before: `{load_before}`; after: `{load_after}`.",
        "",
        "Each msk stage is the release binary a user runs, one thread (`RAYON_NUM_THREADS=1`), timed whole: start-up and file"
        " I/O included, wall clock and CPU time (user + system; on a loaded machine the wall clock also counts the time other"
        " processes hold the cores). Frames are the rows of the file the run writes. \"First frame alone\" is the same"
        " command over `--time 0 0`: its start-up (model, inputs, splines, everything before the first frame) plus one frame;"
        " \"CPU ms/frame after start-up\" is (whole - first frame alone) / (frames - 1) in CPU time.",
        "SO, SCSO and JRA use the model's reserves plus the trial's residual actuators (`spine_flexion_residuals.xml`: the"
        " free base's five unactuated coordinates and the 24 unlocked rib coordinates, optimal force 1); the marker noise"
        f" leaves every frame infeasible without them. ID, SO, SCSO, MuscleAnalysis and JRA low-pass the coordinates at {LOWPASS:g} Hz"
        " and read IK's motion; JRA reads SO's forces. Scale is mass only (to 74 kg); the other stages use the unscaled model,"
        " the one the trial was generated from.",
        "OpenSim 4.6 runs the same files through its Python API, one process per stage (tools/bench/spine_opensim.py): its"
        " time is from constructing the tool (which loads the model) to the end of its run; interpreter start-up and"
        f" `import opensim` are excluded. Its SO runs {OPENSIM_SO_FRAMES} frames. \"Ratio whole\" is OpenSim's time over msk's"
        " wall time for the same frames; \"ratio per frame\" is OpenSim's (time - its start-up) / frames over msk's CPU ms/frame"
        " after start-up, OpenSim's start-up being its model read and `initSystem()`, timed apart in the same process.",
        "",
        *lines,
        "",
        *[f"- {e}" for e in extra],
        *[f"- {n}" for n in b.notes],
        "",
        "## Issue 24's targets on this run",
        "",
        *targets,
        "",
    ]
    return "\n".join(text)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--bin", default=str(ROOT / "target" / "release"))
    p.add_argument("--model", required=True)
    p.add_argument("--work", required=True)
    p.add_argument("--opensim-python")
    p.add_argument("--doc")
    a = p.parse_args()
    b = Bench(a)
    load_before = uptime()
    gen, _ = timed([b.exe("msk-fixtures"), "spine-trial", "--model", b.model, "--out", str(b.trial)], b.w / "generate.log")
    b.stages()
    b.opensim(a.opensim_python)
    text = table(b, load_before, uptime(), gen)
    print(text)
    if a.doc:
        tmp = Path(a.doc + ".tmp")
        tmp.write_text(text)
        tmp.replace(a.doc)


if __name__ == "__main__":
    main()
