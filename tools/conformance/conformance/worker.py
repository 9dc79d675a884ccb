"""Run one case of the case list, every stage, in this process.

`python -m conformance.worker --cases FILE --case NAME --out DIR --bin DIR
--reference DIR --repo DIR` writes `DIR/<case>/rows.json` after every
stage, so that rows already measured survive a crash of OpenSim; a stage
that raises becomes a "failed to run" row naming the side (OpenSim, msk or
the harness) and the error.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tomllib
import traceback

from .context import Context, SideError
from .rows import Row, failed


def stage_runners():
    from .stages import ik, kinematics, loads, paths, properties, scale, tools
    return {
        "properties": properties.run,
        "markers": kinematics.markers,
        "bodies": kinematics.bodies,
        "paths": paths.run,
        "ik": ik.run,
        "id": tools.inverse_dynamics,
        "so": tools.static_optimization,
        "jra": tools.joint_reaction,
        "ma": tools.muscle_analysis,
        "rra": tools.residual_reduction,
        "scale": scale.run,
        "loads": loads.run,
    }


def stages_of(case: dict) -> list[tuple[str, dict]]:
    out = [(k, dict(case.get(k, {}))) for k in case.get("model_stages", [])]
    for spec in case.get("stage", []):
        out.append((spec["kind"], dict(spec)))
    return out


QUANTITY = {"properties": "model properties", "markers": "marker positions (m)",
            "bodies": "body kinematics", "paths": "muscle paths"}


def run_case(case: dict, args) -> list[Row]:
    runners = stage_runners()
    ctx = Context(case, args.out, args.bin, args.reference, args.repo)
    rows: list[Row] = []
    out = os.path.join(ctx.out, "rows.json")

    def save():
        tmp = out + ".tmp"
        with open(tmp, "w") as f:
            json.dump([r.to_json() for r in rows], f, indent=1)
        os.replace(tmp, out)

    for kind, spec in stages_of(case):
        label = spec.get("label", kind)
        try:
            if kind not in runners:
                raise SideError("harness", f"unknown stage kind {kind!r}")
            produced = runners[kind](ctx, spec)
            for r in produced:
                r.speed_note = spec.get("speed_note", "")
            rows.extend(produced)
        except SideError as e:
            rows.append(failed(ctx.name, ctx.model_label, label, spec.get("quantity", QUANTITY.get(kind, kind)), str(e)))
        except Exception as e:
            traceback.print_exc()
            rows.append(failed(ctx.name, ctx.model_label, label, spec.get("quantity", QUANTITY.get(kind, kind)),
                               f"harness: {type(e).__name__}: {e}"))
        save()
    save()
    return rows


def main(argv=None) -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--cases", required=True)
    p.add_argument("--case", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--bin", required=True)
    p.add_argument("--reference", required=True)
    p.add_argument("--repo", required=True)
    args = p.parse_args(argv)
    with open(args.cases, "rb") as f:
        cases = tomllib.load(f)["case"]
    case = next((c for c in cases if c["name"] == args.case), None)
    if case is None:
        print(f"{args.cases}: no case named {args.case!r}", file=sys.stderr)
        return 2
    run_case(case, args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
