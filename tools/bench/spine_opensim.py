#!/usr/bin/env python3
"""OpenSim 4.6 on the spine benchmark's trial, one stage per process.

    spine_opensim.py {ik,id,so,jra} --model M --trial DIR --msk DIR --out DIR [--so-frames N] [--lowpass HZ]

Writes the stage's setup into --out and runs the tool from it; ID, SO and
JRA read msk's IK motion (--msk/ik.mot) and JRA msk's SO forces, so both
programs solve the same problems. Prints one JSON line: the seconds
from constructing the tool (which loads the model) to the end of its
run, the rows of the file it wrote, and its start-up measured apart
(reading the model and building its system, `Model(path).initSystem()`). Run by tools/bench/spine.py with
the interpreter that has `opensim` 4.6 installed.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from xml.sax.saxutils import escape

import opensim as osim

NAME = "spine_flexion"
LUMBAR = "L5_S1_IVDjnt L4_L5_IVDjnt L3_L4_IVDjnt L2_L3_IVDjnt L1_L2_IVDjnt T12_L1_IVDjnt"
RATE = 100.0


def rows_of(path: Path) -> int:
    lines = path.read_text(errors="replace").splitlines()
    for i, ln in enumerate(lines):
        if ln.strip().lower() == "endheader":
            return sum(1 for x in lines[i + 2:] if x.strip())
    raise ValueError(f"{path}: no endheader")


def document(body: str) -> str:
    return f'<?xml version="1.0" encoding="UTF-8" ?>\n<OpenSimDocument Version="40000">\n{body}\n</OpenSimDocument>\n'


def last_time(trc: Path) -> float:
    lines = [ln for ln in trc.read_text().splitlines()[5:] if ln.strip()]
    return float(lines[-1].split("\t")[1])


def analyze(a, out: Path, analysis: str, t1: float) -> str:
    return document(f"""<AnalyzeTool name="{NAME}">
  <model_file>{a.model}</model_file>
  <replace_force_set>false</replace_force_set>
  <force_set_files>{a.trial / f'{NAME}_residuals.xml'}</force_set_files>
  <results_directory>{out}</results_directory>
  <output_precision>8</output_precision>
  <initial_time>0</initial_time>
  <final_time>{t1}</final_time>
  <solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>
  <AnalysisSet name="Analyses"><objects>
    {analysis}
  </objects><groups /></AnalysisSet>
  <ControllerSet name="Controllers"><objects /><groups /></ControllerSet>
  <external_loads_file>{a.trial / f'{NAME}_loads.xml'}</external_loads_file>
  <states_file />
  <coordinates_file>{a.msk / 'ik.mot'}</coordinates_file>
  <speeds_file />
  <lowpass_cutoff_frequency_for_coordinates>{a.lowpass}</lowpass_cutoff_frequency_for_coordinates>
</AnalyzeTool>""")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("stage", choices=["ik", "id", "so", "jra"])
    p.add_argument("--model", required=True)
    p.add_argument("--trial", type=Path, required=True)
    p.add_argument("--msk", type=Path, required=True)
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--so-frames", type=int, default=5)
    p.add_argument("--lowpass", type=float, default=6.0)
    a = p.parse_args()
    osim.Logger.setLevelString("warn")
    out = (a.out / a.stage).resolve()
    out.mkdir(parents=True, exist_ok=True)
    trc = a.trial / f"{NAME}_markers.trc"
    t1 = last_time(trc)
    common = "<on>true</on><start_time>0</start_time><end_time>{t}</end_time><step_interval>1</step_interval><in_degrees>true</in_degrees>"
    if a.stage == "ik":
        markers = [m.getName() for m in osim.Model(a.model).getMarkerSet()]
        tasks = "\n".join(f'<IKMarkerTask name="{escape(n)}"><apply>true</apply><weight>1</weight></IKMarkerTask>' for n in markers)
        setup = document(f"""<InverseKinematicsTool name="{NAME}">
  <results_directory>{out}</results_directory>
  <model_file>{a.model}</model_file>
  <constraint_weight>Inf</constraint_weight>
  <accuracy>1e-5</accuracy>
  <IKTaskSet name="tasks"><objects>{tasks}</objects><groups /></IKTaskSet>
  <marker_file>{trc}</marker_file>
  <coordinate_file>Unassigned</coordinate_file>
  <time_range>0 {t1}</time_range>
  <report_errors>false</report_errors>
  <output_motion_file>{out / 'ik.mot'}</output_motion_file>
  <report_marker_locations>false</report_marker_locations>
</InverseKinematicsTool>""")
        make, result = osim.InverseKinematicsTool, out / "ik.mot"
    elif a.stage == "id":
        setup = document(f"""<InverseDynamicsTool name="{NAME}">
  <results_directory>{out}</results_directory>
  <model_file>{a.model}</model_file>
  <time_range>0 {t1}</time_range>
  <forces_to_exclude>Muscles</forces_to_exclude>
  <external_loads_file>{a.trial / f'{NAME}_loads.xml'}</external_loads_file>
  <coordinates_file>{a.msk / 'ik.mot'}</coordinates_file>
  <lowpass_cutoff_frequency_for_coordinates>{a.lowpass}</lowpass_cutoff_frequency_for_coordinates>
  <output_gen_force_file>id.sto</output_gen_force_file>
</InverseDynamicsTool>""")
        make, result = osim.InverseDynamicsTool, out / "id.sto"
    elif a.stage == "so":
        t = (a.so_frames - 1) / RATE
        analysis = f"""<StaticOptimization name="StaticOptimization">{common.format(t=t)}
      <use_model_force_set>true</use_model_force_set>
      <activation_exponent>2</activation_exponent>
      <use_muscle_physiology>true</use_muscle_physiology>
      <optimizer_convergence_criterion>0.0001</optimizer_convergence_criterion>
      <optimizer_max_iterations>100</optimizer_max_iterations>
    </StaticOptimization>"""
        setup = analyze(a, out, analysis, t)
        make, result = osim.AnalyzeTool, out / f"{NAME}_StaticOptimization_force.sto"
    else:
        analysis = f"""<JointReaction name="JointReaction">{common.format(t=t1)}
      <forces_file>{a.msk / 'so' / 'so_StaticOptimization_force.sto'}</forces_file>
      <joint_names>{LUMBAR}</joint_names>
      <apply_on_bodies>child</apply_on_bodies>
      <express_in_frame>child</express_in_frame>
    </JointReaction>"""
        setup = analyze(a, out, analysis, t1)
        make, result = osim.AnalyzeTool, out / f"{NAME}_JointReaction_ReactionLoads.sto"
    path = out / "setup.xml"
    path.write_text(setup)
    # Its start-up, measured apart: the model read and its system built.
    t0 = time.perf_counter()
    osim.Model(a.model).initSystem()
    startup = time.perf_counter() - t0
    t0 = time.perf_counter()
    tool = make(str(path))
    ok = tool.run()
    dt = time.perf_counter() - t0
    if ok is False:
        raise SystemExit(f"OpenSim's {a.stage} tool returned failure")
    print(json.dumps({"seconds": dt, "frames": rows_of(result), "startup": startup}))


if __name__ == "__main__":
    main()
