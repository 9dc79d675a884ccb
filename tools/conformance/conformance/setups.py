"""Tool setup files relocated for a run, and setups generated for cases.

`relocate` copies an OpenSim tool setup into a case folder with every
input path made absolute (relative to the original setup's folder, as
OpenSim resolves them; Windows separators accepted) and every output sent
into the case folder, so that OpenSim and msk read the same inputs and the
reference folder is never written. It can also set the time window and
override any element. One harness-side repair: the misspelled root
`InverseKinemtaticsTool` of opensim-core's IK setup (OpenSim 4.6 rejects
it, OpenSim 3 read it) is renamed `InverseKinematicsTool` for both tools.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET

INPUT_TAGS = {
    "model_file", "coordinates_file", "states_file", "speeds_file",
    "external_loads_file", "marker_file", "marker_set_file", "coordinate_file",
    "forces_file", "controls_file", "datafile",
    "desired_kinematics_file", "task_set_file", "constraints_file",
}
LIST_INPUT_TAGS = {"force_set_files"}
OUTPUT_FILE_TAGS = {
    "output_motion_file", "output_model_file", "output_scale_file",
    "output_marker_file", "output_body_forces_file",
}
TOOL_TAGS = {
    "InverseKinematicsTool", "InverseDynamicsTool", "AnalyzeTool", "ScaleTool",
    "RRATool",
}
MISSPELLED = {"InverseKemtaticsTool": "InverseKinematicsTool",
              "InverseKinemtaticsTool": "InverseKinematicsTool"}


def _unset(text: str | None) -> bool:
    return text is None or not text.strip() or text.strip() == "Unassigned"


def _absolute(path: str, base: str) -> str:
    path = path.strip().replace("\\", "/")
    return os.path.normpath(path if os.path.isabs(path) else os.path.join(base, path))


def tool_element(root: ET.Element) -> ET.Element:
    """The tool element: the root itself or the OpenSimDocument's child."""
    if root.tag in TOOL_TAGS or root.tag in MISSPELLED:
        return root
    for child in root:
        if child.tag in TOOL_TAGS or child.tag in MISSPELLED:
            return child
    raise ValueError(f"no tool element (one of {sorted(TOOL_TAGS)}) under <{root.tag}>")


def relocate(src: str, dst: str, out_dir: str, window: tuple[float, float] | None = None,
             set_text: dict[str, str] | None = None) -> ET.Element:
    """Write `src` to `dst` with absolute inputs and outputs in `out_dir`.

    ScaleTool setups get paths relative to `dst` instead: OpenSim's
    ScaleTool prefixes every file name with the setup's folder, absolute
    or not (`ScaleTool::getPathToSubject`, `ModelScaler::processModel`).
    """
    base = os.path.dirname(os.path.abspath(src))
    here = os.path.dirname(os.path.abspath(dst))
    tree = ET.parse(src)
    root = tree.getroot()
    tool = tool_element(root)
    if tool.tag in MISSPELLED:
        tool.tag = MISSPELLED[tool.tag]
    relative = tool.tag == "ScaleTool"

    def place(path: str) -> str:
        return os.path.relpath(path, here) if relative else path

    for el in root.iter():
        if "file" in el.attrib and not _unset(el.attrib["file"]):
            el.attrib["file"] = place(_absolute(el.attrib["file"], base))
        if el.tag in INPUT_TAGS and not _unset(el.text):
            el.text = place(_absolute(el.text, base))
        elif el.tag in LIST_INPUT_TAGS and not _unset(el.text):
            el.text = " ".join(place(_absolute(p, base)) for p in el.text.split())
        elif el.tag in OUTPUT_FILE_TAGS and not _unset(el.text):
            el.text = place(os.path.join(out_dir, os.path.basename(el.text.strip().replace("\\", "/"))))
        elif el.tag == "output_gen_force_file" and not _unset(el.text):
            el.text = os.path.basename(el.text.strip().replace("\\", "/"))
    res = tool.find("results_directory")
    if res is None:
        res = ET.SubElement(tool, "results_directory")
    res.text = place(out_dir)
    if window is not None:
        set_window(tool, *window)
    for tag, text in (set_text or {}).items():
        found = list(tool.iter(tag))
        if not found:
            found = [ET.SubElement(tool, tag)]
        for el in found:
            el.text = text
    os.makedirs(os.path.dirname(os.path.abspath(dst)), exist_ok=True)
    os.makedirs(out_dir, exist_ok=True)
    tree.write(dst, encoding="UTF-8", xml_declaration=True)
    return tool


def set_window(tool: ET.Element, t0: float, t1: float) -> None:
    """Set a tool's time window (and its analyses' start and end times)."""
    if tool.tag in ("InverseKinematicsTool", "InverseDynamicsTool"):
        el = tool.find("time_range")
        if el is None:
            el = ET.SubElement(tool, "time_range")
        el.text = f"{float(t0)!r} {float(t1)!r}"
    elif tool.tag in ("AnalyzeTool", "RRATool"):
        for tag, value in (("initial_time", t0), ("final_time", t1)):
            el = tool.find(tag)
            if el is None:
                el = ET.SubElement(tool, tag)
            el.text = repr(float(value))
        for tag, value in (("start_time", t0), ("end_time", t1)):
            for el in tool.iter(tag):
                el.text = repr(float(value))
    else:
        raise ValueError(f"no time window for <{tool.tag}>")


def read_tool(path: str) -> ET.Element:
    return tool_element(ET.parse(path).getroot())


def text_of(tool: ET.Element, tag: str, default: str = "") -> str:
    el = tool.find(f".//{tag}")
    return el.text.strip() if el is not None and el.text else default


def window_of(tool: ET.Element) -> tuple[float, float] | None:
    """The tool's time window as its setup says."""
    if tool.tag == "AnalyzeTool":
        t0, t1 = text_of(tool, "initial_time"), text_of(tool, "final_time")
        if t0 and t1:
            return float(t0), float(t1)
        return None
    tr = tool.find("time_range")
    if tr is not None and tr.text and len(tr.text.split()) == 2:
        a, b = tr.text.split()
        return float(a), float(b)
    return None


def document(tool_xml: str) -> str:
    """An OpenSimDocument around a tool element's XML text."""
    return f'<?xml version="1.0" encoding="UTF-8" ?>\n<OpenSimDocument Version="40600">\n{tool_xml}\n</OpenSimDocument>\n'
