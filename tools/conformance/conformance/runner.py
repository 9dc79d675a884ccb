"""Running msk's release binaries and timing both sides.

`Msk.run` calls one binary (single-threaded, `RAYON_NUM_THREADS=1`, so
that its cost compares with OpenSim's single-threaded tools) and raises
`MskError` with the tail of its stderr when it exits non-zero.

Costs are CPU time (user and system), not wall time, so that other work on
the machine changes them little: msk's from the child's resource usage,
OpenSim's (run in this process) from `time.process_time`. They are
measured as two runs of the same stage: over the full window
(N frames) and over a short one (n frames, usually 1). The steady cost
per frame is `(T_N - T_n) / (N - n)`; the start-up is what remains of the
short run, `T_n - n * per_frame` (model loading, file reading, splines,
the first frame's set-up). msk runs are repeated and the fastest taken;
OpenSim runs once. When the two runs differ by less than the timer's
noise (3 ms, or 1 % of the short run for OpenSim's seconds-long start-ups)
the per-frame cost is reported as an upper bound, and the ratio compares
the two sides' whole runs instead (`report.ratio`).
"""

from __future__ import annotations

import os
import resource
import subprocess
import time
from typing import Callable

from .rows import Timing

# Two runs of the same binary differ by a few milliseconds on an idle
# machine: differences below this are not a measurement.
RESOLUTION_S = 0.003


class MskError(RuntimeError):
    """An msk binary exited non-zero."""


class Msk:
    def __init__(self, bin_dir: str, log_dir: str):
        self.bin_dir = bin_dir
        self.log_dir = log_dir
        self.env = dict(os.environ, RAYON_NUM_THREADS="1")
        self.last_stdout = ""

    def run(self, binary: str, args: list[str], log: str | None = None) -> float:
        """Run `binary args`; return the CPU time it used, in seconds."""
        exe = os.path.join(self.bin_dir, binary)
        cmd = [exe, *[str(a) for a in args]]
        p, dt = _run_cpu_timed(cmd, self.env)
        self.last_stdout = p.stdout
        if log:
            os.makedirs(self.log_dir, exist_ok=True)
            with open(os.path.join(self.log_dir, log), "w") as f:
                f.write("$ " + " ".join(cmd) + "\n" + p.stdout + p.stderr)
        if p.returncode != 0:
            tail = (p.stderr.strip() or p.stdout.strip()).splitlines()[-3:]
            raise MskError(f"{binary} exited {p.returncode}: " + " / ".join(tail))
        return dt


def resolution(short_s: float) -> float:
    """The smallest difference between a full and a short run that is a measurement."""
    return max(RESOLUTION_S, 0.01 * short_s)


def _run_cpu_timed(cmd: list[str], env: dict) -> tuple[subprocess.CompletedProcess, float]:
    """Run `cmd`; return its result and the CPU time (user + system, s) it used."""
    with subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                          env=env) as proc:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        out, err = proc.communicate()
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    return subprocess.CompletedProcess(cmd, proc.returncode, out, err), cpu


def two_window(run_full: Callable[[], float], frames_full: int,
               run_short: Callable[[], float] | None, frames_short: int,
               repeats: int = 1, method: str = "") -> Timing:
    """Start-up and per-frame cost from a full and a short run (see module docs)."""
    if run_short is None or frames_full <= frames_short:
        full = min(run_full() for _ in range(max(repeats, 1)))
        return Timing(startup_s=None, per_frame_ms=1e3 * full / max(frames_full, 1),
                      frames=frames_full, method=method or "total / frames", whole_s=full)
    # Interleaved, so that a change in the machine's load meets both windows.
    pairs = [(run_full(), run_short()) for _ in range(max(repeats, 1))]
    full = min(f for f, _ in pairs)
    short = min(s for _, s in pairs)
    method = method or f"({frames_full} - {frames_short} frames) difference"
    res = resolution(short)
    if full - short < res:
        # The frames cost less than the runs' noise: an upper bound.
        per_frame = res / (frames_full - frames_short)
        return Timing(startup_s=short, per_frame_ms=1e3 * per_frame, frames=frames_full,
                      method=method + "; below resolution, upper bound", upper_bound=True,
                      whole_s=full)
    per_frame = (full - short) / (frames_full - frames_short)
    startup = max(short - frames_short * per_frame, 0.0)
    return Timing(startup_s=startup, per_frame_ms=1e3 * per_frame, frames=frames_full,
                  method=method, whole_s=full)


def timed(fn: Callable[[], object]) -> Callable[[], float]:
    """Wrap `fn` so that calling it returns its wall time."""
    def run() -> float:
        t0 = time.process_time()
        fn()
        return time.process_time() - t0
    return run
