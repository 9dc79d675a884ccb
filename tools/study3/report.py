"""The study-3 report (tools/study3/Snakefile, rule `report`).

Formats what the msk binaries computed (msk-normalize collect, test and
fit CSVs, msk-model posture's splits) into Markdown tables in the layout of
the thesis' tables C.1 to C.5 and D.1, the counts of figure 5.2 as a table
and a radar SVG, b against flexion (figure 5.3) and the L1/L2 forces raw
and normalized (figure 5.1) as SVGs, with the thesis' own counts and b
values beside. No statistics are computed here: every r, p, b and R^2 comes
from msk-normalize. Standard library only; output is deterministic.

    python report.py --out OUT --models lifting,cyclist --flexions 0,...,120
                     --masses 50,...,100 --report OUT/report/study3.md
"""

import argparse
import csv
import math
import os
import sys

TECHNIQUES = ["BWDN", "SDN", "BWON", "BWPCN"]
LEVELS = ["L1L2", "L2L3", "L3L4", "L4L5", "L5S1"]
LEVEL_NAME = {"L1L2": "L1/L2", "L2L3": "L2/L3", "L3L4": "L3/L4", "L4L5": "L4/L5", "L5S1": "L5/S1"}
TABLE_NO = {"L1L2": "C.1", "L2L3": "C.2", "L3L4": "C.3", "L4L5": "C.4", "L5S1": "C.5"}
MODEL_NAME = {
    "lifting": "the project's lifting model (fixtures/models/lifting_75kg.osim, 58 muscles)",
    "cyclist": "the FATLS-lineage cyclist model (spine-models/fatls_cyclist, 520 muscles)",
}

# The thesis' own results (chapter 5 and appendix C), for comparison.
# Figure 5.2's counts: tasks with p >= 0.05 in tables C.1 to C.5 (SDN of
# 12 tasks: not applicable at Flex 0; the others of 13).
THESIS_COUNTS = {
    "L1L2": {"BWDN": 0, "SDN": 0, "BWON": 13, "BWPCN": 13},
    "L2L3": {"BWDN": 0, "SDN": 0, "BWON": 13, "BWPCN": 13},
    "L3L4": {"BWDN": 0, "SDN": 0, "BWON": 13, "BWPCN": 13},
    "L4L5": {"BWDN": 3, "SDN": 3, "BWON": 13, "BWPCN": 13},
    "L5S1": {"BWDN": 5, "SDN": 3, "BWON": 13, "BWPCN": 13},
}
# Table D.1: BWON's b (N) at L1/L2 per flexion (0 to 120 by 10).
THESIS_B_L1L2 = [4.4, -90.9, -174.4, -252.4, -334.4, -414.1, -476.4, -522.2, -566.3,
                 -611.4, -697.6, -701.4, -591.0]
# Chapter 5.5: the mean BWPCN b over the tasks at L2/L3.
THESIS_BWPCN_B_L2L3_MEAN = 1.1927
COLOURS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
           "#7f7f7f", "#bcbd22", "#17becf", "#393b79", "#637939", "#843c39"]


def read_csv(p):
    with open(p, newline="") as f:
        return list(csv.DictReader(f))


def fnum(s):
    return float(s) if s not in ("", "N/A", None) else None


def fmt(v, d=2):
    if v is None:
        return "N/A"
    s = f"{v:.{d}f}"
    return "0." + "0" * d if s in ("-0." + "0" * d,) else s


class Level:
    """One model's level: the forces table, the tests and the fits."""

    def __init__(self, out, model, level):
        d = os.path.join(out, model, "tables")
        rows = read_csv(os.path.join(d, f"{level}.csv"))
        self.bw = [float(r["bw"]) for r in rows]
        self.forces = {k: [float(r[k]) for r in rows] for k in rows[0] if k != "bw"}
        self.test = {}
        for r in read_csv(os.path.join(d, f"{level}_test.csv")):
            self.test[(r["column"], r["method"])] = r
        self.fit = {}
        for r in read_csv(os.path.join(d, f"{level}_fit.csv")):
            self.fit[(r["column"], r["model"])] = r

    def rp(self, task, method):
        r = self.test[(task, method)]
        return fnum(r["r"]), fnum(r["p"])

    def success(self, task, method):
        return self.test[(task, method)]["successful"] == "yes"

    def b(self, task, method):
        return fnum(self.test[(task, method)]["coefficient_b"])

    def r2(self, task, model):
        return float(self.fit[(task, model)]["r_squared"])

    def normalized(self, task, method):
        """The normalized forces, as msk-normalize defines them (for plots)."""
        y, x = self.forces[task], self.bw
        if method == "Raw":
            return y
        if method == "BWDN":
            return [a / b for a, b in zip(y, x)]
        if method == "SDN":
            return [a / s for a, s in zip(y, self.forces["Flex0"])]
        b = self.b(task, method)
        if method == "BWON":
            return [(a - b) / w for a, w in zip(y, x)]
        return [a / w ** b for a, w in zip(y, x)]


def count(level, tasks, method):
    return sum(1 for t in tasks if not (method == "SDN" and t == "Flex0") and level.success(t, method))


# ---------------------------------------------------------------- SVG ----

def svg_open(w, h):
    return [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" '
            f'viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="11">',
            f'<rect width="{w}" height="{h}" fill="white"/>']


def nice_range(vals):
    lo, hi = min(vals), max(vals)
    if hi == lo:
        hi, lo = hi + 1, lo - 1
    pad = 0.05 * (hi - lo)
    return lo - pad, hi + pad


def panel(out, x0, y0, w, h, series, title, xlabel, ylabel):
    """A line plot: series is [(label, colour, xs, ys)]."""
    xs = [x for _, _, sx, _ in series for x in sx]
    ys = [y for _, _, _, sy in series for y in sy if y is not None and math.isfinite(y)]
    xl, xh = nice_range(xs)
    yl, yh = nice_range(ys)
    px = lambda x: x0 + 45 + (x - xl) / (xh - xl) * (w - 55)
    py = lambda y: y0 + h - 30 - (y - yl) / (yh - yl) * (h - 50)
    out.append(f'<rect x="{x0 + 45}" y="{y0 + 20}" width="{w - 55}" height="{h - 50}" '
               'fill="none" stroke="#888"/>')
    out.append(f'<text x="{x0 + w / 2:.1f}" y="{y0 + 14}" text-anchor="middle">{title}</text>')
    out.append(f'<text x="{x0 + w / 2:.1f}" y="{y0 + h - 4}" text-anchor="middle">{xlabel}</text>')
    out.append(f'<text x="{x0 + 10}" y="{y0 + h / 2:.1f}" text-anchor="middle" '
               f'transform="rotate(-90 {x0 + 10} {y0 + h / 2:.1f})">{ylabel}</text>')
    for v in (yl, (yl + yh) / 2, yh):
        out.append(f'<text x="{x0 + 43}" y="{py(v) + 4:.1f}" text-anchor="end" font-size="9">{v:.3g}</text>')
    for v in (xl, (xl + xh) / 2, xh):
        out.append(f'<text x="{px(v):.1f}" y="{y0 + h - 18}" text-anchor="middle" font-size="9">{v:.3g}</text>')
    for _, colour, sx, sy in series:
        pts = " ".join(f"{px(x):.1f},{py(y):.1f}" for x, y in zip(sx, sy))
        out.append(f'<polyline points="{pts}" fill="none" stroke="{colour}" stroke-width="1.2"/>')


def legend(out, x, y, items):
    for k, (label, colour) in enumerate(items):
        out.append(f'<rect x="{x}" y="{y + 14 * k}" width="10" height="10" fill="{colour}"/>')
        out.append(f'<text x="{x + 14}" y="{y + 14 * k + 9}">{label}</text>')


def radar(out, cx, cy, r, counts, title):
    """Figure 5.2: one axis per level, one polygon per technique (0 to 13)."""
    n = len(LEVELS)
    ang = [-math.pi / 2 + 2 * math.pi * k / n for k in range(n)]
    out.append(f'<text x="{cx}" y="{cy - r - 22}" text-anchor="middle">{title}</text>')
    for ring in (13 / 4, 13 / 2, 3 * 13 / 4, 13):
        pts = " ".join(f"{cx + r * ring / 13 * math.cos(a):.1f},{cy + r * ring / 13 * math.sin(a):.1f}" for a in ang)
        out.append(f'<polygon points="{pts}" fill="none" stroke="#ccc"/>')
    for lvl, a in zip(LEVELS, ang):
        out.append(f'<line x1="{cx}" y1="{cy}" x2="{cx + r * math.cos(a):.1f}" y2="{cy + r * math.sin(a):.1f}" stroke="#ccc"/>')
        out.append(f'<text x="{cx + (r + 14) * math.cos(a):.1f}" y="{cy + (r + 14) * math.sin(a) + 4:.1f}" '
                   f'text-anchor="middle">{LEVEL_NAME[lvl]}</text>')
    for k, t in enumerate(TECHNIQUES):
        # Offset each technique a little so equal polygons stay visible.
        s = 1 - 0.025 * k
        pts = " ".join(f"{cx + r * s * counts[l][t] / 13 * math.cos(a):.1f},"
                       f"{cy + r * s * counts[l][t] / 13 * math.sin(a):.1f}" for l, a in zip(LEVELS, ang))
        out.append(f'<polygon points="{pts}" fill="{COLOURS[k]}" fill-opacity="0.12" '
                   f'stroke="{COLOURS[k]}" stroke-width="1.5"/>')


def write(path, lines):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(tmp, path)


# ------------------------------------------------------------- report ----

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    ap.add_argument("--models", required=True)
    ap.add_argument("--flexions", required=True)
    ap.add_argument("--masses", required=True)
    ap.add_argument("--report", required=True)
    a = ap.parse_args()
    models = a.models.split(",")
    flexions = [int(f) for f in a.flexions.split(",")]
    masses = [int(m) for m in a.masses.split(",")]
    tasks = [f"Flex{f}" for f in flexions]
    data = {m: {lvl: Level(a.out, m, lvl) for lvl in LEVELS} for m in models}
    folder = os.path.dirname(os.path.abspath(a.report))
    os.makedirs(folder, exist_ok=True)
    counts = {m: {lvl: {t: count(data[m][lvl], tasks, t) for t in TECHNIQUES} for lvl in LEVELS} for m in models}

    md = []
    md.append("# Study 3: normalizing lumbar spine forces to body weight")
    md.append("")
    md.append("Generated by `make study3` (tools/study3/Snakefile, tools/study3/report.py) from the")
    md.append(f"workflow's results under `out/study3/`: {len(models)} models x {len(masses)} body masses "
              f"({masses[0]} to {masses[-1]} kg) x {len(flexions)} static trunk flexions "
              f"({flexions[0]} to {flexions[-1]} deg), {len(models) * len(masses) * len(flexions)} simulations "
              "of static optimization (msk-so) then joint reactions (msk-jra) at L1/L2 to L5/S1; per level "
              "and task the four techniques of thesis chapter 5 fitted across the masses and tested "
              "(msk-normalize collect, test, fit). Every number below comes from those binaries; this "
              "file only lays them out.")
    md.append("")
    md.append("## Models and postures")
    md.append("")
    for m in models:
        md.append(f"- **{m}**: {MODEL_NAME.get(m, m)}.")
    md.append("")
    md.append("Both models have the five lumbar levels L1/L2 to L5/S1 as joints with flexion coordinates; "
              "the reactions are those on the lower vertebra (the joint's child) in its frame, and the "
              "force analysed is their resultant, as in the thesis. Each model is scaled to every mass "
              "with `msk-scale --mass` (mass distribution kept, no geometric scaling), and posed by "
              "`msk-model posture` (lumbopelvic ratio of Bruno et al. 2015; see `docs/study3.md`'s "
              "section *Postures* below for the split). The pelvis residual actuators "
              "(tools/pipeline/residual_actuators.xml) carry the body weight; the legs hang vertical "
              "(the hips flex with the pelvis), so no hip moment loads the lumbar muscles. Neither model "
              "has passive intervertebral structures here (see *Differences from the thesis*).")
    md.append("")
    md.append("Pelvic and lumbar flexion per task (from `msk-model posture`, the same for both models):")
    md.append("")
    md.append("| Task | lumbopelvic ratio | pelvis (deg) | lumbar (deg) | L5/S1 | L4/L5 | L3/L4 | L2/L3 | L1/L2 |")
    md.append("|---|---|---|---|---|---|---|---|---|")
    for f in flexions:
        with open(os.path.join(a.out, "postures", f"{models[0]}_f{f}.txt")) as fh:
            line = fh.read().strip()
        # "flexion F deg: ratio R, pelvis P deg, lumbar L deg (L5_S1 a, L4_L5 b, ...)"
        head, _, levels = line.partition("(")
        parts = dict(p.strip().split(" ")[:2] for p in head.split(":")[1].split(","))
        lv = [p.strip().split(" ")[1] for p in levels.split(")")[0].split(",")]
        md.append(f"| Flex {f} | {float(parts['ratio']):.3f} | {float(parts['pelvis']):.2f} | "
                  f"{float(parts['lumbar']):.2f} | " + " | ".join(f"{float(v):.2f}" for v in lv) + " |")
    md.append("")

    # Figure 5.2 counts.
    md.append("## Tasks successfully normalized (figure 5.2)")
    md.append("")
    md.append("A technique normalizes a task when the Pearson correlation of the normalized forces with "
              "body weight is not significant (p >= 0.05). Counts of 13 tasks (SDN: of 12, Flex 0 is "
              "its reference); the thesis' counts from its tables C.1 to C.5.")
    md.append("")
    md.append("| Level | " + " | ".join(f"{t} thesis | " + " | ".join(f"{t} {m}" for m in models) for t in TECHNIQUES) + " |")
    md.append("|---|" + "---|" * (len(TECHNIQUES) * (1 + len(models))))
    for lvl in LEVELS:
        cells = []
        for t in TECHNIQUES:
            cells.append(str(THESIS_COUNTS[lvl][t]))
            cells.extend(str(counts[m][lvl][t]) for m in models)
        md.append(f"| {LEVEL_NAME[lvl]} | " + " | ".join(cells) + " |")
    md.append("")
    md.append("![Figure 5.2: tasks successfully normalized per technique and level](study3/study3_radar.svg)")
    md.append("")

    # Acceptance 4.
    md.append("## The thesis' finding on each model")
    md.append("")
    md.append("The thesis (5.4): BWON and BWPCN remove the correlation with body weight in every task and "
              "level, BWDN and SDN fail in most, and the BWON and BWPCN fits have R^2 above 0.99.")
    md.append("")
    for m in models:
        on = [counts[m][l]["BWON"] for l in LEVELS]
        pc = [counts[m][l]["BWPCN"] for l in LEVELS]
        dn = sum(counts[m][l]["BWDN"] for l in LEVELS)
        sd = sum(counts[m][l]["SDN"] for l in LEVELS)
        r2 = [(data[m][l].r2(t, k), l, t, k) for l in LEVELS for t in tasks for k in ("y=ax+b", "y=ax^b")]
        low = min(r2)
        holds = [
            ("BWON normalizes every task at every level", all(c == 13 for c in on),
             f"{sum(on)} of 65"),
            ("BWPCN normalizes every task at every level", all(c == 13 for c in pc),
             f"{sum(pc)} of 65"),
            ("BWDN fails in most tasks", dn < 65 / 2, f"normalizes {dn} of 65"),
            ("SDN fails in most tasks", sd < 60 / 2, f"normalizes {sd} of 60"),
            ("R^2 of every BWON and BWPCN fit above 0.99", low[0] > 0.99,
             f"lowest {low[0]:.5f} ({low[3]} at {LEVEL_NAME[low[1]]}, {low[2]})"),
        ]
        md.append(f"**{m}**:")
        md.append("")
        for text, ok, detail in holds:
            md.append(f"- {text}: {'holds' if ok else '**does not hold**'} ({detail}).")
        md.append("")

    # Tables C.1 to C.5.
    for m in models:
        md.append(f"## Correlations with body weight, {m} model (tables C.1 to C.5)")
        md.append("")
        md.append("Pearson r and p between body weight and the resultant force, raw and normalized; "
                  "**bold**: a significant correlation remains after normalizing (unsuccessful). "
                  "SDN divides by the same model's Flex 0 force, so it is N/A at Flex 0.")
        md.append("")
        for lvl in LEVELS:
            L = data[m][lvl]
            md.append(f"Table {TABLE_NO[lvl]} ({m}): {LEVEL_NAME[lvl]} resultant force")
            md.append("")
            md.append("| Task | Raw r | Raw p | BWDN r | BWDN p | SDN r | SDN p | BWON r | BWON p | BWPCN r | BWPCN p |")
            md.append("|---|---|---|---|---|---|---|---|---|---|---|")
            for f, t in zip(flexions, tasks):
                cells = []
                for meth in ["Raw"] + TECHNIQUES:
                    r, p = L.rp(t, meth)
                    rs, ps = fmt(r), fmt(p, 3)
                    if meth != "Raw" and p is not None and p < 0.05:
                        rs, ps = f"**{rs}**", f"**{ps}**"
                    cells += [rs, ps]
                md.append(f"| Flex {f} | " + " | ".join(cells) + " |")
            md.append("")

    # Table D.1 and figure 5.3.
    md.append("## Coefficient b (table D.1, figure 5.3)")
    md.append("")
    md.append("BWON's b (N) of y = ax + b and BWPCN's b of y = ax^b per task and level; the thesis' "
              "BWON b at L1/L2 is its table D.1.")
    md.append("")
    for m in models:
        md.append(f"BWON b (N), {m}:")
        md.append("")
        md.append("| Task | " + " | ".join(LEVEL_NAME[l] for l in LEVELS) + " | thesis L1/L2 |")
        md.append("|---|" + "---|" * (len(LEVELS) + 1))
        for k, (f, t) in enumerate(zip(flexions, tasks)):
            th = f"{THESIS_B_L1L2[f // 10]:.1f}" if f % 10 == 0 and 0 <= f // 10 < len(THESIS_B_L1L2) else ""
            md.append(f"| Flex {f} | " + " | ".join(f"{data[m][l].b(t, 'BWON'):.1f}" for l in LEVELS) + f" | {th} |")
        md.append("")
        md.append(f"BWPCN b, {m}:")
        md.append("")
        md.append("| Task | " + " | ".join(LEVEL_NAME[l] for l in LEVELS) + " |")
        md.append("|---|" + "---|" * len(LEVELS))
        for f, t in zip(flexions, tasks):
            md.append(f"| Flex {f} | " + " | ".join(f"{data[m][l].b(t, 'BWPCN'):.4f}" for l in LEVELS) + " |")
        mean = sum(data[m]["L2L3"].b(t, "BWPCN") for t in tasks) / len(tasks)
        md.append("")
        md.append(f"Mean BWPCN b over the tasks at L2/L3: {mean:.4f} (thesis: {THESIS_BWPCN_B_L2L3_MEAN}).")
        md.append("")
    md.append("![Figure 5.3: coefficient b of BWON and BWPCN against flexion](study3/study3_b.svg)")
    md.append("")

    # R^2.
    md.append("## R^2 of the BWON and BWPCN fits")
    md.append("")
    md.append("Lowest R^2 over the 13 tasks per level (msk-normalize fit: y = ax + b by least squares, "
              "y = ax^b by nonlinear least squares).")
    md.append("")
    md.append("| Model | fit | " + " | ".join(LEVEL_NAME[l] for l in LEVELS) + " |")
    md.append("|---|---|" + "---|" * len(LEVELS))
    for m in models:
        for k, name in (("y=ax+b", "BWON"), ("y=ax^b", "BWPCN")):
            md.append(f"| {m} | {name} | " + " | ".join(f"{min(data[m][l].r2(t, k) for t in tasks):.5f}" for l in LEVELS) + " |")
    md.append("")

    # Figure 5.1.
    md.append("## L1/L2 resultant force, raw and normalized (figure 5.1)")
    md.append("")
    md.append("![Figure 5.1: L1/L2 resultant forces raw and normalized against body weight, 13 tasks](study3/study3_l1l2.svg)")
    md.append("")
    md.append("L1/L2 resultant force (N) per body mass and task:")
    md.append("")
    for m in models:
        L = data[m]["L1L2"]
        md.append(f"{m}:")
        md.append("")
        md.append("| Body mass (kg) | " + " | ".join(f"Flex {f}" for f in flexions) + " |")
        md.append("|---|" + "---|" * len(flexions))
        for i, k in enumerate(masses):
            md.append(f"| {k} | " + " | ".join(f"{L.forces[t][i]:.0f}" for t in tasks) + " |")
        md.append("")

    md.append("## Differences from the thesis")
    md.append("")
    md.append(DISCUSSION_MARKER)
    md.append("")
    write(a.report, md)

    # Figures.
    w = 260 * 3 + 40
    svg = svg_open(w, 360)
    radar(svg, 150, 170, 100, THESIS_COUNTS, "thesis (tables C.1-C.5)")
    for k, m in enumerate(models[:2]):
        radar(svg, 150 + 270 * (k + 1), 170, 100, counts[m], f"{m} model")
    legend(svg, 20, 290, [(t, COLOURS[k]) for k, t in enumerate(TECHNIQUES)])
    svg.append("</svg>")
    write(os.path.join(folder, "study3_radar.svg"), svg)

    svg = svg_open(2 * 360 + 120, 280 * len(models) + 20)
    for i, m in enumerate(models):
        for j, meth in enumerate(("BWON", "BWPCN")):
            series = [(LEVEL_NAME[l], COLOURS[k], flexions, [data[m][l].b(t, meth) for t in tasks])
                      for k, l in enumerate(LEVELS)]
            panel(svg, 10 + 360 * j, 10 + 280 * i, 350, 270, series, f"{m}: {meth} b",
                  "trunk flexion (deg)", "b (N)" if meth == "BWON" else "b")
    legend(svg, 2 * 360 + 20, 30, [(LEVEL_NAME[l], COLOURS[k]) for k, l in enumerate(LEVELS)])
    svg.append("</svg>")
    write(os.path.join(folder, "study3_b.svg"), svg)

    svg = svg_open(5 * 230 + 110, 240 * len(models) + 20)
    for i, m in enumerate(models):
        L = data[m]["L1L2"]
        for j, meth in enumerate(["Raw"] + TECHNIQUES):
            series = [(t, COLOURS[k], L.bw, L.normalized(t, meth)) for k, t in enumerate(tasks)
                      if not (meth == "SDN" and t == "Flex0")]
            panel(svg, 10 + 230 * j, 10 + 240 * i, 225, 230, series, f"{m}: {meth}", "body weight (N)",
                  "force (N)" if meth == "Raw" else "normalized")
    legend(svg, 5 * 230 + 20, 20, [(f"Flex {f}", COLOURS[k]) for k, f in enumerate(flexions)])
    svg.append("</svg>")
    write(os.path.join(folder, "study3_l1l2.svg"), svg)


# docs/study3.md replaces this line with tools/study3/discussion.md.
DISCUSSION_MARKER = "<!-- discussion: tools/study3/discussion.md -->"

if __name__ == "__main__":
    sys.exit(main())
