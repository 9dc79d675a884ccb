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


def timed(cmd: list[str], log: Path) -> float:
    """Wall seconds of `cmd`; raises with the log's tail when it fails."""
    t0 = time.perf_counter()
    with open(log, "w") as f:
        r = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT)
    dt = time.perf_counter() - t0
    if r.returncode != 0:
        tail = log.read_text(errors="replace")[-2000:]
        raise RuntimeError(f"{' '.join(cmd)} exited {r.returncode}:\n{tail}")
    return dt


class Bench:
    def __init__(self, a):
        self.bin = Path(a.bin).resolve()
        self.model = str(Path(a.model).resolve())
        self.w = Path(a.work).resolve()
        self.w.mkdir(parents=True, exist_ok=True)
        self.trial = self.w / "trial"
        self.rows: list[dict] = []
        self.notes: list[str] = []

    def exe(self, name: str) -> str:
        return str(self.bin / name)

    def run(self, stage: str, cmd: list[str], output: Path | None, *, first_frame: list[str] | None = None,
            first_output: Path | None = None) -> dict:
        log = self.w / f"{stage.split()[0].lower()}.log"
        row = {"stage": stage}
        try:
            row["whole_s"] = timed(cmd, log)
            row["frames"] = rows_of(output) if output else 1
            if first_frame is not None:
                row["startup_s"] = timed(first_frame, self.w / f"{stage.split()[0].lower()}_first.log")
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

    opensim_rows: list[dict] = []


def uptime() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    except OSError:
        return "uptime unavailable"


def table(b: Bench, load_before: str, load_after: str, generate_s: float) -> str:
    osim = {r["stage"]: r for r in b.opensim_rows}
    key = {"IK": "ik", "ID": "id", "SO": "so", "JRA (every lumbar level)": "jra"}
    lines = [
        "| stage | frames | whole run (s) | ms/frame (whole) | first frame alone (s) | ms/frame after start-up | OpenSim 4.6 | ratio whole | ratio per frame |",
        "|---|---:|---:|---:|---:|---:|---|---:|---:|",
    ]
    trial_total = 0.0
    for r in b.rows:
        if "error" in r:
            lines.append(f"| {r['stage']} | | failed: {r['error']} | | | | | | |")
            continue
        n = r["frames"]
        whole = r["whole_s"]
        per = 1000 * whole / n
        st = r.get("startup_s")
        after = f"{1000 * (whole - st) / (n - 1):.3f}" if st is not None and n > 1 else ""
        o = osim.get(key.get(r["stage"], ""))
        ocell = rw = rf = ""
        if o and "error" not in o:
            ocell = f"{o['seconds']:.2f} s / {o['frames']} frames ({1000 * o['seconds'] / o['frames']:.0f} ms/frame)"
            rf = f"{(o['seconds'] / o['frames']) / (whole / n):.0f}"
            if o["frames"] == n:
                rw = f"{o['seconds'] / whole:.0f}"
        elif o:
            ocell = f"failed: {o['error']}"
        if r["stage"] in ("IK", "ID", "SO", "JRA (every lumbar level)"):
            trial_total += whole
        lines.append(
            f"| {r['stage']} | {n} | {whole:.3f} | {per:.3f} | {'' if st is None else f'{st:.3f}'} | {after} | {ocell} | {rw} | {rf} |")
    shares = []
    for r in b.rows:
        if r["stage"] in ("IK", "ID", "SO", "JRA (every lumbar level)") and "whole_s" in r:
            shares.append(f"{r['stage'].split()[0]} {100 * r['whole_s'] / trial_total:.0f} %")
    so = next((r for r in b.rows if r["stage"].startswith("SO") and "whole_s" in r), None)
    scso = next((r for r in b.rows if r["stage"].startswith("SCSO") and "whole_s" in r), None)
    extra = []
    if so and scso:
        def after(r):
            return (r["whole_s"] - r["startup_s"]) / (r["frames"] - 1)
        extra.append(f"SCSO / SO per frame after start-up: {after(scso) / after(so):.2f}")
    text = [
        "# The 520-muscle spine trial benchmark",
        "",
        "Written by `make bench-spine` (tools/bench/spine.py); do not edit by hand.",
        "",
        f"Model: `{Path(b.model).name}` (520 muscles, 117 unlocked coordinates). Trial: `msk-fixtures spine-trial`"
        f" ({NAME}: 300 frames at 100 Hz, trunk flexion-extension, 1 mm marker noise, feet and hand loads; generated in {generate_s:.2f} s).",
        f"Machine: {os.cpu_count()} cores, {platform.machine()}. Load before: `{load_before}`; after: `{load_after}`.",
        "",
        "Every msk figure is the release binary's wall clock, start-up and file I/O included; frames are the rows of the file"
        " the run writes. \"First frame alone\" is the same command over `--time 0 0` (its start-up: model, inputs, splines,"
        " everything before the first frame); \"ms/frame after start-up\" is (whole - first frame alone) / (frames - 1)."
        f" The whole trial (IK, ID, SO, JRA) took {trial_total:.2f} s ({', '.join(shares)}).",
        " SO, SCSO and JRA use the model's reserves plus the trial's residual actuators (`spine_flexion_residuals.xml`: the free base's"
        " five unactuated coordinates and the 24 unlocked rib coordinates, optimal force 1); the marker noise leaves every frame infeasible without them."
        f" ID, SO, SCSO, MuscleAnalysis and JRA low-pass the coordinates at {LOWPASS:g} Hz. OpenSim 4.6 runs the same files through its Python API"
        " (tool construction, model load and run timed inside the process, interpreter start-up and `import opensim` excluded);"
        f" its SO runs {OPENSIM_SO_FRAMES} frames (the ratio per frame compares those).",
        "",
        *lines,
        "",
        *[f"- {e}" for e in extra],
        *[f"- {n}" for n in b.notes],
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
    gen = timed([b.exe("msk-fixtures"), "spine-trial", "--model", b.model, "--out", str(b.trial)], b.w / "generate.log")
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
