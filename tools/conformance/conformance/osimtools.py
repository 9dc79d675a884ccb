"""OpenSim 4.6 through its Python API: loading, logging, running tools.

Imported only inside the worker processes (OpenSim may abort the process
on some inputs; the driver turns that into a row). Logging goes to the
case's log file instead of `opensim.log` in the working folder.
"""

from __future__ import annotations

import os

import opensim as osim

_initialized = False


def init(log_file: str | None = None) -> None:
    global _initialized
    if _initialized:
        return
    osim.Logger.setLevelString("warn")
    try:
        osim.Logger.removeFileSink()
        if log_file:
            osim.Logger.addFileSink(log_file)
    except Exception:
        pass
    _initialized = True


def version() -> str:
    return osim.GetVersionAndDate() if hasattr(osim, "GetVersionAndDate") else osim.__version__


TOOLS = {
    "ik": lambda p: osim.InverseKinematicsTool(p),
    "id": lambda p: osim.InverseDynamicsTool(p),
    "analyze": lambda p: osim.AnalyzeTool(p),
    "scale": lambda p: osim.ScaleTool(p),
    "rra": lambda p: osim.RRATool(p),
}


def run_tool(kind: str, setup: str) -> None:
    """Construct OpenSim's tool from `setup` and run it; raise if it reports failure.

    The ScaleTool's result is not checked: its `run()` returns false
    whenever the MarkerPlacer is not applied (`ScaleTool.cpp`), after
    having written the scaled model; the scale stage checks its outputs.
    """
    cwd = os.getcwd()
    try:
        os.chdir(os.path.dirname(os.path.abspath(setup)))
        tool = TOOLS[kind](setup)
        ok = tool.run()
    finally:
        os.chdir(cwd)
    if ok is False and kind != "scale":
        raise RuntimeError(f"OpenSim's {kind} tool returned failure on {setup}")


def load(path: str):
    """Model and initialized state."""
    model = osim.Model(path)
    state = model.initSystem()
    return model, state
