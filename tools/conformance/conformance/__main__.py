"""`python -m conformance`: run the case list, write results.json and the report.

Each case runs in its own worker process (`worker.py`), `--jobs` of them
at a time (default: one per core). The costs are CPU times of each
worker's own processes (`runner.py`), so running cases side by side
changes them little, while it halves the wall time on two cores; `--jobs
1` runs them one after the other. A worker that dies or times out leaves
the rows it had saved plus a "failed to run" row. Rows are reported in
the case list's order whatever order the cases finish in. Options:
`--only REGEX` (case names), `--list`, `--no-report`, `--jobs N`.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import datetime
import json
import os
import platform
import re
import subprocess
import sys
import time
import tomllib

from . import report
from .rows import failed

HERE = os.path.dirname(os.path.abspath(__file__))


def main(argv=None) -> int:
    root = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
    p = argparse.ArgumentParser(prog="conformance")
    p.add_argument("--cases", default=os.path.join(HERE, "..", "cases.toml"))
    p.add_argument("--bin", default=os.path.join(root, "target", "release"))
    p.add_argument("--out", default=os.path.join(root, "target", "conformance"))
    p.add_argument("--report", default=os.path.join(root, "docs", "conformance.md"))
    p.add_argument("--reference", default=os.environ.get(
        "MSK_REFERENCE_DIR", os.path.join(root, "..", "shared", "reference")))
    p.add_argument("--only", default=None, help="regular expression on case names")
    p.add_argument("--reuse-others", action="store_true",
                   help="with --only: report the other cases from their rows of an earlier run")
    p.add_argument("--list", action="store_true")
    p.add_argument("--no-report", action="store_true")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                   help="cases run side by side (default: one per core)")
    args = p.parse_args(argv)
    args.reference = os.path.abspath(args.reference)
    args.out = os.path.abspath(args.out)
    with open(args.cases, "rb") as f:
        cases = tomllib.load(f)["case"]
    reused = []
    if args.only:
        if args.reuse_others:
            reused = [c for c in cases if not re.search(args.only, c["name"])]
        cases = [c for c in cases if re.search(args.only, c["name"])]
    if args.list:
        for c in cases:
            print(c["name"])
        return 0
    if not os.path.isdir(args.reference):
        print(f"conformance: reference folder {args.reference} not found "
              "(set MSK_REFERENCE_DIR)", file=sys.stderr)
        return 2
    for b in ("msk-model", "msk-ik", "msk-id", "msk-so", "msk-jra", "msk-scale", "msk-ehfm"):
        if not os.path.exists(os.path.join(args.bin, b)):
            print(f"conformance: {b} not found in {args.bin} (cargo build --release)", file=sys.stderr)
            return 2
    os.makedirs(args.out, exist_ok=True)
    started = time.perf_counter()
    all_rows = []
    env = dict(os.environ, PYTHONPATH=os.path.dirname(HERE))
    from .context import slug

    def run_case(case):
        case_dir = os.path.join(args.out, slug(case["name"]))
        rows_file = os.path.join(case_dir, "rows.json")
        if os.path.exists(rows_file):
            os.remove(rows_file)
        t0 = time.perf_counter()
        cmd = [sys.executable, "-m", "conformance.worker", "--cases", os.path.abspath(args.cases),
               "--case", case["name"], "--out", args.out, "--bin", os.path.abspath(args.bin),
               "--reference", args.reference, "--repo", root]
        reason = None
        try:
            proc = subprocess.run(cmd, capture_output=True, text=True, env=env,
                                  timeout=float(case.get("timeout", 900)))
            if proc.returncode != 0:
                tail = " / ".join(proc.stderr.strip().splitlines()[-2:])
                reason = f"worker exited {proc.returncode}: {tail[-300:]}"
            os.makedirs(case_dir, exist_ok=True)
            with open(os.path.join(case_dir, "worker.log"), "w") as f:
                f.write(proc.stdout + proc.stderr)
        except subprocess.TimeoutExpired:
            reason = f"timed out after {case.get('timeout', 900)} s"
        rows = []
        if os.path.exists(rows_file):
            with open(rows_file) as f:
                rows = json.load(f)
        if reason:
            rows.append(failed(case["name"], case.get("model", "").split(":", 1)[-1], "worker",
                               "the rest of the case", reason).to_json())
        seconds = time.perf_counter() - t0
        for r in rows:
            r["case_seconds"] = round(seconds, 1)
        bad = sum(1 for r in rows if r["status"] not in ("pass", "difference"))
        print(f"{case['name']}: {len(rows)} rows, {bad} not passing, {seconds:.1f} s",
              flush=True)
        return rows

    jobs = max(1, args.jobs)
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        for rows in pool.map(run_case, cases):
            all_rows.extend(rows)
    for case in reused:
        rows_file = os.path.join(args.out, slug(case["name"]), "rows.json")
        if os.path.exists(rows_file):
            with open(rows_file) as f:
                all_rows.extend(json.load(f))
        else:
            all_rows.append(failed(case["name"], case.get("model", "").split(":", 1)[-1], "worker",
                                   "the whole case", "not run (--reuse-others found no earlier rows)").to_json())
    cases = cases + reused
    elapsed = time.perf_counter() - started
    meta = {
        "date": datetime.datetime.now().isoformat(timespec="seconds"),
        "elapsed_s": round(elapsed, 1),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, load average at the end {os.getloadavg()[0]:.1f}",
        "python": platform.python_version(),
        "opensim": _opensim_version(),
        "msk_commit": _git(root, "rev-parse", "--short", "HEAD"),
        "msk_dirty": bool(_git(root, "status", "--porcelain", "--untracked-files=no")),
        "cases": len(cases),
        "reused_cases": len(reused),
        "jobs": jobs,
        "models": len({c.get("model") for c in cases if c.get("model")}),
    }
    results = os.path.join(args.out, "results.json")
    with open(results + ".tmp", "w") as f:
        json.dump({"meta": meta, "rows": all_rows}, f, indent=1)
    os.replace(results + ".tmp", results)
    if not args.no_report:
        report.write(args.report, meta, all_rows)
        print(f"wrote {args.report} and {results} ({elapsed:.0f} s)")
    return 0


def _git(root: str, *a: str) -> str:
    try:
        return subprocess.run(["git", "-C", root, *a], capture_output=True, text=True).stdout.strip()
    except OSError:
        return ""


def _opensim_version() -> str:
    try:
        out = subprocess.run([sys.executable, "-c", "import opensim; print(opensim.__version__)"],
                             capture_output=True, text=True, timeout=120)
        return out.stdout.strip() or "unknown"
    except Exception:
        return "unknown"


if __name__ == "__main__":
    sys.exit(main())
