"""Read and write OpenSim's table files the way the project reads them.

Reads `.sto`/`.mot` (legacy Storage versions 0 and 1, SIMM headers, STO
version 3) and `.trc` marker files into a `Table`: a time vector, column
labels and a float matrix (numpy), plus the header's `inDegrees` flag and
its `key=value` metadata. Writes `.mot` files in OpenSim 4's layout
(`version=1`, `nRows`, `nColumns`, `inDegrees`, `endheader`) with
round-trip precision, which both OpenSim and msk read.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass, field

import numpy as np


@dataclass
class Table:
    """One table: `time[i]`, `data[i, j]` for `labels[j]`."""

    labels: list[str]
    time: np.ndarray
    data: np.ndarray
    in_degrees: bool = False
    metadata: dict[str, str] = field(default_factory=dict)
    name: str = ""

    def column(self, label: str) -> np.ndarray:
        return self.data[:, self.labels.index(label)]

    def has(self, label: str) -> bool:
        return label in self.labels


class TableError(ValueError):
    """A file that is not a table this reader understands."""


def read_table(path: str) -> Table:
    """Read a `.sto`, `.mot` or `.trc` file."""
    if path.lower().endswith(".trc"):
        return read_trc(path)
    with open(path, errors="replace") as f:
        lines = f.read().splitlines()
    end = None
    for k, line in enumerate(lines):
        if line.strip().lower() == "endheader":
            end = k
            break
    if end is None:
        raise TableError(f"{path}: no 'endheader' line")
    header = lines[:end]
    metadata: dict[str, str] = {}
    version = None
    name = header[0].strip() if header and "=" not in header[0] else ""
    degrees_line = False
    for line in header:
        text = line.strip()
        if "=" in text:
            key, _, value = text.partition("=")
            metadata[key.strip()] = value.strip()
            if key.strip() == "version":
                version = value.strip()
        elif text.startswith("Angles are in degrees"):
            degrees_line = True
    in_degrees = metadata.get("inDegrees", "").lower() in ("yes", "y", "true")
    # Legacy Storage: version-0 .mot files are in degrees (Storage.cpp).
    if "inDegrees" not in metadata and (version in (None, "0")) and path.lower().endswith(".mot"):
        in_degrees = True
    if degrees_line:
        in_degrees = True
    k = end + 1
    while k < len(lines) and not lines[k].strip():
        k += 1
    if k >= len(lines):
        raise TableError(f"{path}: no column labels after 'endheader'")
    label_line = lines[k]
    if "\t" in label_line:
        labels = [t.strip() for t in label_line.split("\t")]
        while labels and labels[-1] == "":
            labels.pop()
    else:
        labels = label_line.split()
    rows = []
    for lineno, line in enumerate(lines[k + 1 :], start=k + 2):
        parts = line.split()
        if not parts:
            continue
        if len(parts) != len(labels):
            raise TableError(
                f"{path}:{lineno}: {len(parts)} values, expected {len(labels)} (one per label)"
            )
        try:
            rows.append([float(x) for x in parts])
        except ValueError as e:
            raise TableError(f"{path}:{lineno}: {e}") from None
    if not labels or labels[0].lower() not in ("time", "range"):
        raise TableError(f"{path}: first column label is {labels[:1]}, expected 'time'")
    arr = np.array(rows, dtype=float).reshape(len(rows), len(labels))
    return Table(labels[1:], arr[:, 0].copy(), arr[:, 1:].copy(), in_degrees, metadata, name)


def read_trc(path: str) -> Table:
    """Read a `.trc` file: columns `<marker>_tx/_ty/_tz` in the file's units."""
    with open(path, errors="replace") as f:
        lines = f.read().splitlines()
    if len(lines) < 5:
        raise TableError(f"{path}: too short for a .trc file")
    keys = [t for t in lines[1].split("\t") if t.strip()]
    values = [t for t in lines[2].split("\t") if t.strip()]
    meta = dict(zip([k.strip() for k in keys], [v.strip() for v in values]))
    names = [t.strip() for t in lines[3].split("\t") if t.strip()][2:]
    labels = [f"{n}_{a}" for n in names for a in ("tx", "ty", "tz")]
    rows = []
    for lineno, line in enumerate(lines[5:], start=6):
        if not line.strip():
            if rows:
                break
            continue
        parts = line.split("\t")
        vals = [float(p) if p.strip() else float("nan") for p in parts[1 : 2 + 3 * len(names)]]
        if len(vals) != 1 + 3 * len(names):
            raise TableError(f"{path}:{lineno}: {len(vals)} values, expected {1 + 3 * len(names)}")
        rows.append(vals)
    arr = np.array(rows, dtype=float)
    return Table(labels, arr[:, 0].copy(), arr[:, 1:].copy(), False, meta, "markers")


def _atomic_write(path: str, text: str) -> None:
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".tmp-")
    with os.fdopen(fd, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def write_mot(path: str, table: Table) -> None:
    """Write `table` as an OpenSim 4 Storage file (version 1), values to 17 digits."""
    n = len(table.time)
    out = [
        table.name or "Coordinates",
        "version=1",
        f"nRows={n}",
        f"nColumns={len(table.labels) + 1}",
        f"inDegrees={'yes' if table.in_degrees else 'no'}",
        "endheader",
        "\t".join(["time", *table.labels]),
    ]
    for i in range(n):
        out.append("\t".join(repr(float(v)) for v in [table.time[i], *table.data[i]]))
    _atomic_write(path, "\n".join(out) + "\n")


def write_text(path: str, text: str) -> None:
    """Write a text file atomically (no partial file on failure)."""
    _atomic_write(path, text)
