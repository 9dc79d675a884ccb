"""Run OpenSim's RRATool on an RRA setup, writing every output under OUT.

Usage: python opensim_rra.py SETUP.xml OUT_DIR

The setup is copied into OUT_DIR with its input paths made absolute, so
that OpenSim (which changes into the setup's folder) reads the inputs in
place and writes its results, its adjusted model and opensim.log only
under OUT_DIR, never beside the original setup. Prints the wall time of
RRATool.run().
"""
import os
import sys
import time
import xml.etree.ElementTree as ET

import opensim

INPUTS = ("model_file", "external_loads_file", "desired_kinematics_file",
          "task_set_file", "constraints_file")


def main():
    setup, out = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    os.makedirs(out, exist_ok=True)
    opensim.Logger.removeFileSink()
    opensim.Logger.addFileSink(os.path.join(out, "opensim.log"))
    base = os.path.dirname(setup)
    tree = ET.parse(setup)
    tool = tree.getroot().find("RRATool")
    absolute = lambda p: p if os.path.isabs(p) else os.path.join(base, p)
    for tag in INPUTS:
        el = tool.find(tag)
        if el is not None and el.text and el.text.strip():
            el.text = absolute(el.text.strip())
    el = tool.find("force_set_files")
    if el is not None and el.text:
        el.text = " ".join(absolute(p) for p in el.text.split())
    tool.find("results_directory").text = out
    model_out = tool.find("output_model_file")
    name = os.path.basename((model_out.text or "").strip()) or "adjusted_model.osim"
    model_out.text = os.path.join(out, name)
    copy = os.path.join(out, os.path.basename(setup))
    tree.write(copy)
    rra = opensim.RRATool(copy)
    start = time.perf_counter()
    ok = rra.run()
    elapsed = time.perf_counter() - start
    print(f"opensim RRATool.run: {elapsed:.3f} s, ok={ok}")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
