"""Model properties: OpenSim's getters against `msk-model inspect --json`.

Every body (mass, mass centre, inertia), joint (class, parent and child
base frames, both offset frames' transforms, coordinates), coordinate
(motion type, range, default value and speed, locked, clamped,
prescribed), marker (body, location in the body's frame), force (class,
every scalar and Vec3 property as OpenSim reports it after loading, the
control range and optimal force from the getters, one level of curve
objects), and constraint (class, scalar properties, coupler coordinates
and function class) of the OpenSim model is looked up by name in msk's
JSON. A value both report is compared (relative 1e-12: both read the same
decimal text, so only a defect can differ); a field of `REQUIRED` that
msk does not report is a failure ("not reported"); a component msk lists
in `ignored` is a documented unsupported component.

OpenSim side: `Model(path)` and `initSystem()` (defaults and
`<defaults>` blocks applied, old document versions upgraded); getters
from opensim-core `Body.h`, `Coordinate.h`, `Joint.h`, `Muscle.h`,
`ScalarActuator.h`, `CoordinateCouplerConstraint.h`.
"""

from __future__ import annotations

import json
import math
import time

from ..rows import Row, Timing

REL_TOL = 1e-12

REQUIRED = {
    "body": ["mass", "mass_center", "inertia"],
    "joint": ["class", "parent", "child", "coordinates", "parent_frame.translation",
              "parent_frame.orientation", "child_frame.translation", "child_frame.orientation"],
    "coordinate": ["motion_type", "range", "default_value", "default_speed_value", "locked",
                   "clamped", "prescribed"],
    "marker": ["body", "location"],
    "muscle": ["class", "max_isometric_force", "optimal_fiber_length", "tendon_slack_length",
               "pennation_angle_at_optimal", "max_contraction_velocity", "min_control",
               "max_control", "path.wrap_objects"],
    "wrap": ["class", "body", "active", "quadrant", "translation", "xyz_body_rotation"],
    "force": ["class"],
    "actuator": ["class", "optimal_force", "min_control", "max_control"],
    "constraint": ["class"],
}

MOTION = {1: "rotational", 2: "translational", 3: "coupled"}


def _vec(v) -> list[float]:
    return [float(v.get(i)) for i in range(v.size())] if hasattr(v, "size") else list(v)


def _frame(prefix: str, frame) -> dict:
    x = frame.findTransformInBaseFrame()
    return {f"{prefix}.name": frame.getName(), f"{prefix}.body": frame.findBaseFrame().getName(),
            f"{prefix}.translation": _vec(x.p()),
            f"{prefix}.orientation": _vec(x.R().convertRotationToBodyFixedXYZ())}


def _scalar_properties(osim, obj, prefix: str = "", depth: int = 0) -> dict:
    out = {}
    for i in range(obj.getNumProperties()):
        p = obj.getPropertyByIndex(i)
        name = prefix + p.getName()
        t = p.getTypeName()
        if p.isObjectProperty():
            if depth == 0 and not p.isListProperty() and p.size() == 1 and t.endswith("Curve"):
                try:
                    sub = obj.getPropertyByName(p.getName()).getValueAsObject()
                    out.update(_scalar_properties(osim, sub, name + ".", depth + 1))
                except Exception:
                    pass
            continue
        if p.isListProperty() or p.size() != 1:
            if t == "string":
                out[name] = [osim.PropertyHelper.getValueString(p, k) for k in range(p.size())]
            continue
        try:
            if t == "double":
                out[name] = osim.PropertyHelper.getValueDouble(p)
            elif t == "bool":
                out[name] = osim.PropertyHelper.getValueBool(p)
            elif t == "int":
                out[name] = osim.PropertyHelper.getValueInt(p)
            elif t == "string":
                out[name] = osim.PropertyHelper.getValueString(p)
            elif t == "Vec3":
                out[name] = _vec(osim.PropertyHelper.getValueVec3(p, 0))
            elif t == "Vec6":
                out[name] = _vec(osim.PropertyHelper.getValueVec6(p, 0))
        except Exception:
            pass
    return out


def opensim_properties(osim, model, state) -> dict:
    """{kind: {name: {field: value}}} from OpenSim's getters."""
    out = {k: {} for k in KINDS}
    for b in model.getBodySet():
        inertia = b.getInertia()
        out["body"][b.getName()] = {
            "mass": b.getMass(), "mass_center": _vec(b.getMassCenter()),
            "inertia": _vec(inertia.getMoments()) + _vec(inertia.getProducts()),
        }
        ws = b.getWrapObjectSet()
        for k in range(ws.getSize()):
            w = ws.get(k)
            d = {"class": w.getConcreteClassName(), "body": b.getName()}
            d.update(_scalar_properties(osim, w))
            out["wrap"][w.getName()] = d
    for j in model.getJointSet():
        d = {
            "class": j.getConcreteClassName(),
            "parent": j.getParentFrame().findBaseFrame().getName(),
            "child": j.getChildFrame().findBaseFrame().getName(),
            "coordinates": [j.get_coordinates(i).getName() for i in range(j.numCoordinates())],
        }
        d.update(_frame("parent_frame", j.getParentFrame()))
        d.update(_frame("child_frame", j.getChildFrame()))
        out["joint"][j.getName()] = d
    for c in model.getCoordinateSet():
        out["coordinate"][c.getName()] = {
            "joint": c.getJoint().getName(),
            "motion_type": MOTION.get(int(c.getMotionType()), str(c.getMotionType())),
            "range": [c.getRangeMin(), c.getRangeMax()],
            "default_value": c.getDefaultValue(),
            "default_speed_value": c.getDefaultSpeedValue(),
            "locked": bool(c.getDefaultLocked()),
            "clamped": bool(c.getDefaultClamped()),
            "prescribed": bool(c.getDefaultIsPrescribed()),
            "is_free_to_satisfy_constraints": bool(c.get_is_free_to_satisfy_constraints()),
        }
    for m in model.getMarkerSet():
        x = m.getParentFrame().findTransformInBaseFrame()
        loc = x.shiftFrameStationToBase(m.get_location())
        out["marker"][m.getName()] = {
            "body": m.getParentFrame().findBaseFrame().getName(), "location": _vec(loc),
            "fixed": bool(m.get_fixed()),
        }
    for f in model.getForceSet():
        d = {"class": f.getConcreteClassName()}
        d.update(_scalar_properties(osim, f))
        act = osim.ScalarActuator.safeDownCast(f)
        if act is not None:
            d["min_control"] = act.getMinControl()
            d["max_control"] = act.getMaxControl()
        mus = osim.Muscle.safeDownCast(f)
        if mus is not None:
            d["kind"] = "muscle"
            d["max_isometric_force"] = mus.getMaxIsometricForce()
            d["optimal_fiber_length"] = mus.getOptimalFiberLength()
            d["tendon_slack_length"] = mus.getTendonSlackLength()
            d["pennation_angle_at_optimal"] = mus.getPennationAngleAtOptimalFiberLength()
            d["max_contraction_velocity"] = mus.getMaxContractionVelocity()
            gp = mus.getGeometryPath()
            pws = gp.getWrapSet()
            d["path.wrap_objects"] = [pws.get(k).getWrapObjectName() for k in range(pws.getSize())]
            pps = gp.getPathPointSet()
            for k in range(pps.getSize()):
                pt = pps.get(k)
                if pt.getConcreteClassName() not in ("PathPoint", "ConditionalPathPoint"):
                    continue
                x = pt.getParentFrame().findTransformInBaseFrame()
                loc = x.shiftFrameStationToBase(osim.PathPoint.safeDownCast(pt).get_location()) \
                    if pt.getConcreteClassName() == "PathPoint" else \
                    x.shiftFrameStationToBase(osim.ConditionalPathPoint.safeDownCast(pt).get_location())
                d[f"path.point.{pt.getName()}.body"] = pt.getParentFrame().findBaseFrame().getName()
                d[f"path.point.{pt.getName()}.location"] = _vec(loc)
        elif act is not None:
            d["kind"] = "actuator"
            ca = osim.CoordinateActuator.safeDownCast(f)
            if ca is not None:
                d["optimal_force"] = ca.getOptimalForce()
        else:
            d["kind"] = "force"
        out["force"][f.getName()] = d
    for c in model.getConstraintSet():
        d = {"class": c.getConcreteClassName()}
        d.update(_scalar_properties(osim, c))
        cc = osim.CoordinateCouplerConstraint.safeDownCast(c)
        if cc is not None:
            names = cc.getIndependentCoordinateNames()
            d["independent_coordinate_names"] = [names.get(i) for i in range(names.size())]
            d["dependent_coordinate_name"] = cc.getDependentCoordinateName()
            d["coupled_coordinates_function"] = cc.getFunction().getConcreteClassName()
        out["constraint"][c.getName()] = d
    return out


KINDS = ("body", "joint", "coordinate", "marker", "force", "constraint", "wrap")


def _value(v):
    """msk's JSON conventions: non-finite numbers as text, booleans as text in `properties`."""
    if isinstance(v, str):
        if v in ("Inf", "inf", "Infinity"):
            return math.inf
        if v in ("-Inf", "-inf", "-Infinity"):
            return -math.inf
        if v == "NaN":
            return math.nan
        if v.strip().lower() in ("true", "false"):
            return v.strip().lower() == "true"
    if isinstance(v, list):
        return [_value(x) for x in v]
    return v


def _flatten(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        if k in ("parameters", "properties") and isinstance(v, dict):
            out.update(_flatten(v, prefix))
        elif k == "not_in_class":
            continue
        elif k == "path" and isinstance(v, dict):
            out[f"{prefix}path.wrap_objects"] = v.get("wrap_objects", [])
            for pt in v.get("points", []):
                out[f"{prefix}path.point.{pt.get('name')}.body"] = pt.get("body")
                out[f"{prefix}path.point.{pt.get('name')}.location"] = _value(pt.get("location"))
        elif isinstance(v, dict):
            out.update(_flatten(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = _value(v)
    return out


def msk_properties(summary: dict) -> tuple[dict, dict]:
    """msk's JSON as {kind: {name: {field: value}}}, and its ignored components."""
    out = {k: {} for k in KINDS}
    for b in summary.get("bodies", []):
        out["body"][b["name"]] = _flatten({k: v for k, v in b.items() if k != "name"})
    for j in summary.get("joints", []):
        d = _flatten({k: v for k, v in j.items() if k != "name"})
        out["joint"][j["name"]] = d
    for c in summary.get("coordinates", []):
        out["coordinate"][c["name"]] = _flatten({k: v for k, v in c.items() if k != "name"})
    for m in summary.get("markers", []):
        out["marker"][m["name"]] = _flatten({k: v for k, v in m.items() if k != "name"})
    for key in ("muscles", "other_forces", "forces", "actuators"):
        for f in summary.get(key, []):
            out["force"][f["name"]] = _flatten({k: v for k, v in f.items() if k != "name"})
    for c in summary.get("constraints", []):
        out["constraint"][c["name"]] = _flatten({k: v for k, v in c.items() if k != "name"})
    for w in summary.get("wrap_objects", []):
        d = _flatten({k: v for k, v in w.items() if k != "name"})
        if "shape" in d:
            d["class"] = d.pop("shape")
        out["wrap"][w["name"]] = d
    ignored = {i.get("name", ""): i for i in summary.get("ignored", [])}
    return out, ignored


def _difference(a, b) -> float:
    """0 when equal; relative difference for numbers; inf for other mismatches."""
    if isinstance(a, bool) or isinstance(b, bool):
        return 0.0 if bool(a) == bool(b) and isinstance(a, bool) == isinstance(b, bool) else math.inf
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        a, b = float(a), float(b)
        if math.isnan(a) and math.isnan(b):
            return 0.0
        if math.isinf(a) or math.isinf(b):
            return 0.0 if a == b else math.inf
        return abs(a - b) / max(1.0, abs(a))
    if isinstance(a, str) and isinstance(b, str):
        return 0.0 if a.strip() == b.strip() else math.inf
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return math.inf
        return max((_difference(x, y) for x, y in zip(a, b)), default=0.0)
    if isinstance(a, (int, float)) and isinstance(b, str):
        try:
            return _difference(a, float(b))
        except ValueError:
            return math.inf
    return math.inf


def _is_triple(v) -> bool:
    return isinstance(v, list) and len(v) == 3 and all(isinstance(x, (int, float)) for x in v)


def _body_fixed_xyz(angles) -> "np.ndarray":
    import numpy as np
    r = np.eye(3)
    for axis, a in enumerate(angles):
        c, s_ = math.cos(a), math.sin(a)
        m = np.eye(3)
        i, j = [(1, 2), (0, 2), (0, 1)][axis]
        m[i, i], m[j, j] = c, c
        m[i, j], m[j, i] = (-s_, s_) if axis != 1 else (s_, -s_)
        r = r @ m
    return r


def _rotation_difference(a, b) -> float:
    """Largest element difference of the two rotations (0 for equivalent triples)."""
    import numpy as np
    return float(np.max(np.abs(_body_fixed_xyz(a) - _body_fixed_xyz(b))))


def _fmt(v) -> str:
    s = json.dumps(v) if not isinstance(v, float) else repr(v)
    return s if len(s) < 60 else s[:57] + "..."


def compare(osim_props: dict, msk_props: dict, ignored: dict) -> dict:
    compared = 0
    mismatches = []
    only_opensim: dict[str, int] = {}
    not_reported: dict[str, int] = {}
    missing = []
    unsupported = []
    for kind, comps in osim_props.items():
        for name, fields in comps.items():
            mine = msk_props[kind].get(name)
            if mine is None:
                if name in ignored:
                    unsupported.append(f"{fields.get('class', kind)} {name}: {ignored[name].get('reason', '')}")
                else:
                    missing.append(f"{kind} {name} ({fields.get('class', '')})")
                continue
            req_kind = fields.get("kind", kind) if kind == "force" else kind
            for f in REQUIRED.get(req_kind, []):
                if f not in mine:
                    not_reported[f"{req_kind}.{f}"] = not_reported.get(f"{req_kind}.{f}", 0) + 1
            for f, v in fields.items():
                if f == "kind":
                    continue
                if f not in mine:
                    key = f"{req_kind}.{'path.point' if f.startswith('path.point') else f}"
                    only_opensim[key] = only_opensim.get(key, 0) + 1
                    continue
                compared += 1
                if f.endswith("orientation") and _is_triple(v) and _is_triple(mine[f]):
                    # Body-fixed XYZ angles: one rotation has several triples
                    # (OpenSim's getter converts the frame's rotation back, an
                    # upgraded file keeps its own), so compare the rotations.
                    d = _rotation_difference(v, mine[f])
                else:
                    d = _difference(v, mine[f])
                if d > REL_TOL:
                    mismatches.append((d, f"{kind} {name}.{f}: OpenSim {_fmt(v)}, msk {_fmt(mine[f])}"))
    mismatches.sort(key=lambda x: -x[0] if not math.isnan(x[0]) else -math.inf)
    return {"compared": compared, "mismatches": mismatches, "not_reported": not_reported,
            "missing": missing, "unsupported": unsupported, "only_opensim": only_opensim}


def run(ctx, spec) -> list[Row]:
    osim = ctx.osim()
    row = Row(ctx.name, ctx.model_label, "properties", "model properties",
              tolerance=REL_TOL, tolerance_kind="relative, per value",
              tolerance_source="exact: both read the same decimal text")
    t0 = time.process_time()
    model, state = ctx.osim_model()
    startup = time.process_time() - t0
    props = opensim_properties(osim, model, state)
    osim_s = time.process_time() - t0
    out_json = ctx.path("msk", "inspect.json")
    t = ctx.msk.run("msk-model", ["inspect", "--json", ctx.model_path])
    summary = json.loads(ctx.msk.last_stdout)
    with open(out_json, "w") as f:
        json.dump(summary, f, indent=1)
    mine, ignored = msk_properties(summary)
    result = compare(props, mine, ignored)
    row.frames = result["compared"]
    worst = result["mismatches"][0] if result["mismatches"] else None
    row.worst_rms = worst[0] if worst else 0.0
    row.worst_column = worst[1] if worst else ""
    row.details = {
        "mismatches": len(result["mismatches"]),
        "first_mismatches": [m[1] for m in result["mismatches"][:25]],
        "not_reported": result["not_reported"],
        "missing_in_msk": result["missing"][:50],
        "unsupported": result["unsupported"][:50],
        "opensim_fields_msk_does_not_report": result["only_opensim"],
    }
    row.osim = Timing(startup_s=startup, per_frame_ms=None, frames=None,
                      method=f"load + initSystem; reading every property {1e3 * (osim_s - startup):.0f} ms")
    row.msk = Timing(startup_s=t, per_frame_ms=None, frames=None, method="inspect --json, whole run")
    problems = []
    if result["mismatches"]:
        problems.append(f"{len(result['mismatches'])} values differ")
    if result["not_reported"]:
        n = sum(result["not_reported"].values())
        fields = sorted(result["not_reported"])
        problems.append(f"{n} values not reported by msk ({', '.join(fields[:8])}{'...' if len(fields) > 8 else ''})")
    if result["missing"]:
        problems.append(f"{len(result['missing'])} components missing in msk ({', '.join(result['missing'][:3])})")
    if problems:
        row.status = "FAIL"
        row.reason = "; ".join(problems)
    elif result["unsupported"]:
        row.status = "difference"
        row.reason = f"{len(result['unsupported'])} components msk does not model (listed as ignored): " + "; ".join(result["unsupported"][:3])
    else:
        row.status = "pass"
    return [row]
