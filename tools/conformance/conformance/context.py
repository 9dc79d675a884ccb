"""What a stage runner gets: the case, its folders, both tools, earlier outputs.

Paths in the case list are `ref:<path>` (under the reference folder,
`../shared/reference` or `MSK_REFERENCE_DIR`), `repo:<path>` (under the
repository), `@<stage>.<output>` (an OpenSim output of an earlier stage of
the same case, e.g. `@ik.motion`, `@so.force`) or absolute.
"""

from __future__ import annotations

import os
import re
import time
from contextlib import contextmanager

from .runner import Msk, MskError


class SideError(RuntimeError):
    """A failure of one side (OpenSim, msk or the harness), with that side named."""

    def __init__(self, side: str, message: str):
        super().__init__(f"{side}: {message}")
        self.side = side


def slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("_")


class Context:
    def __init__(self, case: dict, out_root: str, bin_dir: str, reference: str, repo: str):
        self.case = case
        self.name = case["name"]
        self.reference = reference
        self.repo = repo
        self.out = os.path.join(out_root, slug(self.name))
        os.makedirs(self.out, exist_ok=True)
        self.msk = Msk(bin_dir, os.path.join(self.out, "logs"))
        self.produced: dict[str, str] = {}
        self.model_path = self.resolve(case["model"]) if "model" in case else ""
        self.model_label = case.get("model", "").split(":", 1)[-1]
        self._model = None
        self.osim_load_s: float | None = None
        self._poses = None

    def resolve(self, spec: str) -> str:
        spec = spec.strip()
        if spec.startswith("ref:"):
            return os.path.join(self.reference, spec[4:])
        if spec.startswith("repo:"):
            return os.path.join(self.repo, spec[5:])
        if spec.startswith("@"):
            key = spec[1:]
            if key not in self.produced:
                raise SideError("harness", f"{spec}: no earlier stage of this case produced it "
                                           f"(have: {', '.join(sorted(self.produced)) or 'nothing'})")
            return self.produced[key]
        return spec

    def path(self, *parts: str) -> str:
        p = os.path.join(self.out, *parts)
        os.makedirs(os.path.dirname(p), exist_ok=True)
        return p

    def folder(self, *parts: str) -> str:
        p = os.path.join(self.out, *parts)
        os.makedirs(p, exist_ok=True)
        return p

    def osim(self):
        from . import osimtools
        osimtools.init(os.path.join(self.out, "logs", "opensim.log"))
        import opensim
        return opensim

    def osim_model(self):
        """The case's model loaded in OpenSim (once per case), and its state."""
        if self._model is None:
            self.osim()
            from . import osimtools
            with self.side("OpenSim"):
                t0 = time.process_time()
                self._model = osimtools.load(self.model_path)
                self.osim_load_s = time.process_time() - t0
        return self._model

    def poses(self, spec: dict):
        """The case's random poses (generated once; see poses.py)."""
        if self._poses is None:
            from .poses import generate
            with self.side("OpenSim"):
                self._poses = generate(self, int(self.case.get("poses", 20)),
                                       int(self.case.get("seed", 18)))
        return self._poses

    @contextmanager
    def side(self, side: str):
        """Name the side of any exception raised inside."""
        try:
            yield
        except SideError:
            raise
        except MskError as e:
            raise SideError("msk", str(e)) from None
        except Exception as e:
            msg = " ".join(str(e).split())
            raise SideError(side, f"{type(e).__name__}: {msg[:400]}") from None
