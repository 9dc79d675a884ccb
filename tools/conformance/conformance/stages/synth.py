"""Setups the harness writes where the reference has none.

- `ik`: an InverseKinematicsTool setup tracking every model marker the
  `.trc` file has (weight 1), OpenSim's default accuracy 1e-5.
- `id`: an InverseDynamicsTool setup (muscles excluded, OpenSim's usual).
- `so`, `jra`, `ma`: AnalyzeTool setups with a StaticOptimization,
  JointReaction or MuscleAnalysis analysis.
- `trunk_motion`: a smooth motion for SO on the spine models, which ship
  without a trial: every coordinate at its default value except those
  matching `moving` (a regular expression), which follow
  `default + amplitude (1 - cos(pi t / duration)) / 2`; couplers and
  other constraints are then solved by OpenSim's `Model::assemble` at
  each frame; `offsets` adds constants to coordinates (e.g. lifting the
  pelvis clear of a model's foot-ground contact spheres). Its reserves
  (`reserves.xml`): a CoordinateActuator on every unlocked independent
  coordinate, controls unbounded: optimal force `reserve_force` (default
  100, as msk's SO benchmark adds them) on those no muscle crosses (no
  muscle has path points both inside and outside the subtree of the
  coordinate's joint; the free base's six are among them), and a weak
  `crossed_reserve_force` (default 1; 0 for none) on the others, without
  which OpenSim finds both spine models too weak for the motion.

Every path a generated setup names is absolute.
"""

from __future__ import annotations

import re
from xml.sax.saxutils import escape

import numpy as np

from ..setups import document
from ..sto import Table, read_table, write_mot, write_text


def _trc_markers(path: str) -> list[str]:
    with open(path, errors="replace") as f:
        lines = [next(f) for _ in range(4)]
    return [t.strip() for t in lines[3].split("\t") if t.strip()][2:]


def ik(ctx, spec, model: str, out: str) -> str:
    osim = ctx.osim()
    trc = ctx.resolve(spec["markers"])
    names = set(_trc_markers(trc))
    m = osim.Model(model)
    tasks = "\n".join(
        f'      <IKMarkerTask name="{escape(mk.getName())}"><apply>true</apply><weight>1</weight></IKMarkerTask>'
        for mk in m.getMarkerSet() if mk.getName() in names)
    t0, t1 = spec["window"]
    return document(f"""<InverseKinematicsTool name="{spec.get('name', 'trial')}">
  <results_directory>{out}</results_directory>
  <model_file>{model}</model_file>
  <constraint_weight>Inf</constraint_weight>
  <accuracy>{spec.get('accuracy', 1e-5)}</accuracy>
  <IKTaskSet name="tasks"><objects>
{tasks}
  </objects><groups /></IKTaskSet>
  <marker_file>{trc}</marker_file>
  <coordinate_file>Unassigned</coordinate_file>
  <time_range>{t0} {t1}</time_range>
  <report_errors>true</report_errors>
  <output_motion_file>{out}/ik.mot</output_motion_file>
  <report_marker_locations>false</report_marker_locations>
</InverseKinematicsTool>""")


def inverse_dynamics(ctx, spec, model: str, out: str) -> str:
    t0, t1 = spec["window"]
    loads = ctx.resolve(spec["external_loads"]) if spec.get("external_loads") else ""
    return document(f"""<InverseDynamicsTool name="{spec.get('name', 'trial')}">
  <results_directory>{out}</results_directory>
  <model_file>{model}</model_file>
  <time_range>{t0} {t1}</time_range>
  <forces_to_exclude>Muscles</forces_to_exclude>
  <external_loads_file>{loads}</external_loads_file>
  <coordinates_file>{ctx.resolve(spec['coordinates'])}</coordinates_file>
  <lowpass_cutoff_frequency_for_coordinates>{spec.get('lowpass', -1)}</lowpass_cutoff_frequency_for_coordinates>
  <output_gen_force_file>inverse_dynamics.sto</output_gen_force_file>
</InverseDynamicsTool>""")


def _analysis(kind: str, spec: dict, t0: float, t1: float) -> str:
    common = f"<on>true</on><start_time>{t0}</start_time><end_time>{t1}</end_time><step_interval>{spec.get('step_interval', 1)}</step_interval><in_degrees>true</in_degrees>"
    if kind == "so":
        return f"""<StaticOptimization name="StaticOptimization">{common}
      <use_model_force_set>true</use_model_force_set>
      <activation_exponent>2</activation_exponent>
      <use_muscle_physiology>true</use_muscle_physiology>
      <optimizer_convergence_criterion>0.0001</optimizer_convergence_criterion>
      <optimizer_max_iterations>100</optimizer_max_iterations>
    </StaticOptimization>"""
    if kind == "jra":
        return f"""<JointReaction name="JointReaction">{common}
      <forces_file>{spec['forces']}</forces_file>
      <joint_names>{spec.get('joints', 'ALL')}</joint_names>
      <apply_on_bodies>{spec.get('on', 'child')}</apply_on_bodies>
      <express_in_frame>{spec.get('in', 'child')}</express_in_frame>
    </JointReaction>"""
    if kind == "ma":
        return f"""<MuscleAnalysis name="MuscleAnalysis">{common}
      <muscle_list>all</muscle_list>
      <moment_arm_coordinate_list>{spec.get('moment_arm_coordinates', '')}</moment_arm_coordinate_list>
      <compute_moments>{'true' if spec.get('moment_arm_coordinates') else 'false'}</compute_moments>
    </MuscleAnalysis>"""
    raise ValueError(kind)


def analyze(ctx, spec, model: str, out: str, kind: str) -> str:
    t0, t1 = spec["window"]
    if kind == "jra":
        spec = dict(spec, forces=ctx.resolve(spec["forces"]))
    loads = ctx.resolve(spec["external_loads"]) if spec.get("external_loads") else ""
    actuators = " ".join(ctx.resolve(a) for a in spec.get("actuators", []))
    coords = ctx.resolve(spec["coordinates"]) if spec.get("coordinates") else ""
    states = ctx.resolve(spec["states"]) if spec.get("states") else ""
    return document(f"""<AnalyzeTool name="{spec.get('name', 'trial')}">
  <model_file>{model}</model_file>
  <replace_force_set>false</replace_force_set>
  <force_set_files>{actuators}</force_set_files>
  <results_directory>{out}</results_directory>
  <output_precision>{spec.get('output_precision', 20)}</output_precision>
  <initial_time>{t0}</initial_time>
  <final_time>{t1}</final_time>
  <solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>
  <AnalysisSet name="Analyses"><objects>
    {_analysis(kind, spec, t0, t1)}
  </objects><groups /></AnalysisSet>
  <ControllerSet name="Controllers"><objects /><groups /></ControllerSet>
  <external_loads_file>{loads}</external_loads_file>
  <states_file>{states}</states_file>
  <coordinates_file>{coords}</coordinates_file>
  <speeds_file />
  <lowpass_cutoff_frequency_for_coordinates>{spec.get('lowpass', -1)}</lowpass_cutoff_frequency_for_coordinates>
</AnalyzeTool>""")


def trunk_motion(ctx, spec) -> tuple[str, str]:
    """Write the motion and the reserves; return their paths."""
    osim = ctx.osim()
    model, state = ctx.osim_model()
    rate, duration = float(spec.get("rate", 100.0)), float(spec.get("duration", 1.0))
    amplitude = float(spec.get("amplitude", 0.05))
    moving = re.compile(spec["moving"])
    coords = list(model.getCoordinateSet())
    dependent = set()
    for c in model.getConstraintSet():
        cc = osim.CoordinateCouplerConstraint.safeDownCast(c)
        if cc is not None and c.isEnforced(state):
            dependent.add(cc.getDependentCoordinateName())
    names = [c.getName() for c in coords]
    time = np.arange(int(round(duration * rate)) + 1) / rate
    q = np.zeros((len(time), len(coords)))
    for i, t in enumerate(time):
        for c in coords:
            if c.getDefaultLocked() or c.getName() in dependent:
                continue
            v = c.getDefaultValue() + float(spec.get("offsets", {}).get(c.getName(), 0.0))
            if moving.search(c.getName()):
                v += amplitude * (1.0 - np.cos(np.pi * t / duration)) / 2.0
            c.setValue(state, float(v), False)
        model.assemble(state)
        q[i] = [c.getValue(state) for c in coords]
    motion = ctx.path("inputs", "trunk_motion.mot")
    write_mot(motion, Table(names, time, q, in_degrees=False, name="trunk motion"))
    crossed = _crossed_coordinates(osim, model)
    acts = []
    for c in coords:
        if c.getDefaultLocked() or c.getName() in dependent:
            continue
        if c.getName() in crossed:
            f = spec.get("crossed_reserve_force", 1.0)
            if not f:
                continue
        else:
            f = spec.get("reserve_force", 100.0)
        acts.append(f"""      <CoordinateActuator name="reserve_{escape(c.getName())}">
        <coordinate>{escape(c.getName())}</coordinate>
        <optimal_force>{f}</optimal_force>
        <min_control>-Inf</min_control><max_control>Inf</max_control>
      </CoordinateActuator>""")
    reserves = ctx.path("inputs", "reserves.xml")
    write_text(reserves, f"""<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40600">
  <ForceSet name="reserves">
    <objects>
{chr(10).join(acts)}
    </objects>
    <groups />
  </ForceSet>
</OpenSimDocument>
""")
    return motion, reserves


def _crossed_coordinates(osim, model) -> set[str]:
    """Coordinates of joints that some muscle's path points straddle."""
    parent = {}
    for j in model.getJointSet():
        parent[j.getChildFrame().findBaseFrame().getName()] = (j.getParentFrame().findBaseFrame().getName(), j)

    def ancestors(body: str) -> list:
        out = []
        while body in parent:
            body, j = parent[body]
            out.append(j.getName())
        return out

    path_bodies = []
    for k in range(model.getMuscles().getSize()):
        pps = model.getMuscles().get(k).getGeometryPath().getPathPointSet()
        path_bodies.append({pps.get(i).getParentFrame().findBaseFrame().getName() for i in range(pps.getSize())})
    joints = set()
    for bodies in path_bodies:
        chains = [set(ancestors(b)) for b in bodies]
        union, inter = set().union(*chains), set.intersection(*chains) if chains else set()
        joints |= union - inter
    crossed = set()
    for j in model.getJointSet():
        if j.getName() in joints:
            crossed |= {j.get_coordinates(k).getName() for k in range(j.numCoordinates())}
    return crossed


def make(ctx, spec: dict, kind: str) -> str:
    """Write the stage's generated setup into the case folder; return its path."""
    model = ctx.resolve(spec["model"]) if spec.get("model") else ctx.model_path
    out = ctx.folder("generated", spec.get("label", kind))
    if spec.get("trunk_motion"):
        motion, reserves = trunk_motion(ctx, spec["trunk_motion"])
        spec = dict(spec, coordinates=motion, actuators=[*spec.get("actuators", []), reserves])
    if kind == "ik":
        text = ik(ctx, spec, model, out)
    elif kind == "id":
        text = inverse_dynamics(ctx, spec, model, out)
    else:
        text = analyze(ctx, spec, model, out, kind)
    path = ctx.path("generated", f"{spec.get('label', kind)}_setup.xml")
    write_text(path, text)
    return path
