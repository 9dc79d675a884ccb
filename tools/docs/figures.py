#!/usr/bin/env python3
"""Write docs/figures.md from the outputs of `make pipeline` and `make -C tools/ehfm all`.

    python3 tools/docs/figures.py --bin target/release --fixtures fixtures \
        --pipeline out/pipeline --ehfm out/ehfm > docs/figures.md

`make figures` runs both workflows and this script. Every number in the
file is computed here from those outputs (nothing is typed in), so the
document is regenerated, not edited. Standard library only.
"""

import argparse
import csv
import json
import math
import os
import subprocess
import sys

TRIALS = ["stoop_slow", "stoop_natural", "stoop_fast", "squat_slow", "squat_natural", "squat_fast"]
GRAVITY = 9.80665


def read_sto(path):
    """Columns of an OpenSim .sto/.mot file as {name: [values]} and inDegrees."""
    with open(path) as f:
        lines = f.read().splitlines()
    in_degrees = False
    for i, line in enumerate(lines):
        if line.strip().lower() == "indegrees=yes":
            in_degrees = True
        if line.strip() == "endheader":
            names = lines[i + 1].split("\t")
            rows = [list(map(float, l.split())) for l in lines[i + 2 :] if l.strip()]
            return {n: [r[k] for r in rows] for k, n in enumerate(names)}, in_degrees
    sys.exit(f"error: {path}: no 'endheader' line")


def rms(values):
    return math.sqrt(sum(v * v for v in values) / len(values)) if values else float("nan")


def model_info(bin_dir, model):
    out = subprocess.run(
        [os.path.join(bin_dir, "msk-model"), "inspect", model, "--json"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    d = json.loads(out)
    rotational = {c["name"] for c in d["coordinates"] if c["motion_type"] == "rotational"}
    return d["total_mass"], rotational


def ik_worst(ik_path, truth_path, rotational):
    """Worst rotational coordinate RMS (deg) of IK against the prescribed motion, paired by time."""
    ik, ik_deg = read_sto(ik_path)
    truth, truth_deg = read_sto(truth_path)
    index = {round(t, 6): k for k, t in enumerate(truth["time"])}
    pairs = [(j, index[round(t, 6)]) for j, t in enumerate(ik["time"]) if round(t, 6) in index]
    worst = (0.0, "")
    for name in sorted(rotational & set(ik) & set(truth)):
        a = ik[name] if ik_deg else [math.degrees(v) for v in ik[name]]
        b = truth[name] if truth_deg else [math.degrees(v) for v in truth[name]]
        e = rms([a[j] - b[k] for j, k in pairs])
        if e > worst[0]:
            worst = (e, name)
    return worst


def phase(path, name):
    """Start and end time of a phase of `msk-ehfm cycle`'s phases file."""
    with open(path) as f:
        for line in f:
            words = line.split()
            if words and words[0] == name:
                return float(words[1]), float(words[2])
    sys.exit(f"error: {path}: no phase '{name}'")


def so_unsolved(diagnostics):
    cols, _ = read_sto(diagnostics)
    status = cols["status"]
    return sum(1 for s in status if s != 0), len(status)


def pipeline_table(args, mass, rotational):
    weight = mass * GRAVITY
    rows = []
    for t in TRIALS:
        d = args.pipeline
        if not os.path.exists(os.path.join(d, f"{t}_jra_so.sto")):
            continue
        ik_rms, ik_col = ik_worst(
            os.path.join(d, f"{t}_ik.mot"),
            os.path.join(args.fixtures, "trials", f"{t}_coordinates.mot"),
            rotational,
        )
        res, _ = read_sto(os.path.join(d, f"{t}_residuals.sto"))
        force = math.sqrt(sum(rms(res[f"pelvis_t{a}_force"]) ** 2 for a in "xyz"))
        bad, frames = so_unsolved(os.path.join(d, f"{t}_so", "so_StaticOptimization_diagnostics.sto"))
        jra, _ = read_sto(os.path.join(d, f"{t}_jra_so.sto"))
        comp = jra["L5_S1_compression"]
        handling = phase(os.path.join(d, f"{t}_phases.txt"), "handling")
        # Approach 1 puts the box's weight on the hands at once: the
        # compression steps there by design; elsewhere a step is noise.
        at_switch = [
            any(a <= edge <= b for edge in handling) for a, b in zip(jra["time"], jra["time"][1:])
        ]
        steps = [abs(b - a) for a, b in zip(comp, comp[1:])]
        smooth = max(s for s, switch in zip(steps, at_switch) if not switch)
        switch = max((s for s, sw in zip(steps, at_switch) if sw), default=0.0)
        with open(os.path.join(d, f"{t}_peaks.csv")) as f:
            cycle = next(r for r in csv.DictReader(f) if r["column"] == "L5_S1_compression")
        rows.append(
            f"| {t} | {ik_rms:.2f} deg ({ik_col}) | {force:.1f} N, {100 * force / weight:.1f} % BW "
            f"| {bad} / {frames} | {max(comp):.0f} N / {float(cycle['max']):.0f} N | {min(comp):.0f} N "
            f"| {smooth:.0f} N | {switch:.0f} N |"
        )
    return weight, rows


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--bin", required=True)
    p.add_argument("--fixtures", required=True)
    p.add_argument("--pipeline", required=True)
    p.add_argument("--ehfm", required=True)
    args = p.parse_args()
    model = os.path.join(args.fixtures, "models", "lifting_75kg.osim")
    mass, rotational = model_info(args.bin, model)
    weight, rows = pipeline_table(args, mass, rotational)
    out = [
        "# Figures on the project's fixtures",
        "",
        "Generated by `make figures` (`tools/docs/figures.py` over the outputs of",
        "`make pipeline` and `make -C tools/ehfm all`); do not edit by hand.",
        f"Lifting model {mass:.1f} kg (body weight {weight:.1f} N), 10 kg box, six",
        "trials of `fixtures/trials` (markers with 1 mm noise at 120 Hz, two force plates).",
        "",
        "## The pipeline (EHF&M approach 1, `tools/pipeline`)",
        "",
        "IK: the worst rotational coordinate's RMS against the prescribed motion.",
        "Pelvis residual force: the magnitude of the RMS of the three residual forces.",
        "L5/S1 compression: the largest frame of the trial, and the largest point of",
        "the 101-point handling cycle; its smallest frame (tensile if negative); its",
        "largest change from one frame to the next, apart from the two steps where",
        "approach 1 switches the box's weight on and off the hands (given last).",
        "",
        "| trial | IK worst coordinate RMS | pelvis residual force RMS | SO frames unsolved "
        "| L5/S1 peak compression (raw / cycle) | L5/S1 smallest | largest step between frames "
        "| step as the box is picked up or set down |",
        "|---|---|---|---|---|---|---|---|",
        *rows,
        "",
        "## The five hand-load approaches (`tools/ehfm`)",
        "",
        "Per trial, `msk-ehfm compare` over the handling phase (`T_compare.md`).",
        "",
    ]
    for t in TRIALS:
        path = os.path.join(args.ehfm, f"{t}_compare.md")
        if os.path.exists(path):
            out += [f"### {t}", "", open(path).read().strip(), ""]
    agreement = os.path.join(args.ehfm, "agreement.md")
    if os.path.exists(agreement):
        out += [
            "## Agreement of the approaches across trials (`msk-ehfm agreement`)",
            "",
            open(agreement).read().strip(),
            "",
        ]
    print("\n".join(out))


if __name__ == "__main__":
    main()
