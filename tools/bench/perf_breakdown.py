#!/usr/bin/env python3
"""Where a stage's time goes, from a `perf record -g` profile (docs/performance.md).

    perf record -F 2000 --call-graph dwarf,16384 -o so.data target/release/msk-so ...
    perf script -i so.data -F ip,sym > so.txt
    perf_breakdown.py so.txt --seconds 0.84 --frames 300 --stage so

Each sample goes to the first category (in the stage's list order) whose
pattern appears anywhere in its call stack, so a category counts what runs
under it (inclusive), and the categories do not overlap. `--seconds` is the
run's CPU time (user + system), `--frames` its frame count: the table then
gives each category's share and its CPU milliseconds per frame of the run
(start-up included, spread over the frames). Only the standard library.
"""

from __future__ import annotations

import argparse
import collections

# (pattern in a stack frame's symbol, category), first match wins.
STAGES = {
    "so": [
        ("DualActiveSet::factor", "dual solver: normal matrix formed and factored"),
        ("line_search", "dual solver: line search"),
        ("DualActiveSet::primal", "dual solver: activations from multipliers (A'y)"),
        ("DualActiveSet", "dual solver: the rest (residual, Newton solve, flat rows)"),
        ("FrameSolver", "frame solver (outside the dual solver)"),
        ("evaluate_path", "fill: muscle paths (points, wrapping)"),
        ("SparseMomentArms", "fill: moment arms"),
        ("optimal_force", "fill: muscle force-length-velocity"),
        ("InverseDynamicsStep", "fill: inverse dynamics"),
        ("unit_generalized_force", "fill: reserve and residual columns"),
        ("fill", "fill: the rest"),
        ("record_row", "force file rows"),
        ("GcvSpline", "start-up: coordinate splines"),
        ("motion::", "start-up: motion processing"),
        ("osim::", "start-up: model read"),
        ("xml::", "start-up: model read"),
        ("write", "output files"),
    ],
    "ik": [
        ("normal_equations", "normal equations J'J"),
        ("cholesky", "step factorization and solve"),
        ("Solver::evaluate", "residuals and Jacobian"),
        ("Solver::solve", "solver: the rest"),
        ("osim::", "start-up: model read"),
        ("xml::", "start-up: model read"),
        ("trc", "start-up: marker file"),
        ("write", "output files"),
    ],
    "ma": [
        ("evaluate_path", "muscle paths (points, wrapping)"),
        ("decimal", "output: number formatting"),
        ("write", "output: the rest"),
        ("muscles::evaluate", "muscle states"),
        ("push_row", "result tables"),
        ("update_positions", "kinematics"),
        ("update_velocities", "kinematics"),
        ("GcvSpline", "start-up: coordinate splines"),
        ("osim::", "start-up: model read"),
        ("xml::", "start-up: model read"),
    ],
}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("script", help="output of perf script -F ip,sym")
    p.add_argument("--seconds", type=float, required=True, help="the run's CPU seconds")
    p.add_argument("--frames", type=int, required=True)
    p.add_argument("--stage", choices=sorted(STAGES), required=True)
    a = p.parse_args()
    cats = STAGES[a.stage]
    counts: collections.Counter[str] = collections.Counter()
    total = 0
    with open(a.script, errors="replace") as f:
        for block in f.read().split("\n\n"):
            lines = [ln.strip() for ln in block.strip().splitlines() if ln.strip()]
            if not lines:
                continue
            total += 1
            name = next((n for pat, n in cats if any(pat in ln for ln in lines)), "other")
            counts[name] += 1
    print(f"| {a.stage}: category | share | CPU ms/frame |")
    print("|---|---:|---:|")
    for name, n in counts.most_common():
        print(f"| {name} | {100 * n / total:.1f} % | {1000 * a.seconds * n / total / a.frames:.3f} |")
    print(f"| ({total} samples) | | {1000 * a.seconds / a.frames:.3f} |")


if __name__ == "__main__":
    main()
