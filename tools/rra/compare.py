"""Compare msk-rra's outputs with OpenSim 4.6 RRATool's on the same setup.

Usage: python3 compare.py MSK_DIR OSIM_DIR NAME BODY [MSK_STDOUT OSIM_LOG]

Prints one line per quantity of issue 22's acceptance 1: the adjusted
mass centre of BODY (mm), the recommended total mass change (kg, from
msk-rra's stdout and opensim.log), the RMS difference of every pErr column
(degrees for rotations, mm for translations; the largest is reported)
and, for FX..MZ, the RMS of the difference of the residual actuator
forces over OpenSim's times as a percentage of OpenSim's RMS. Plain
Python, no third-party modules.
"""
import math
import os
import re
import sys


def read_sto(path):
    with open(path) as f:
        lines = f.read().splitlines()
    end = next(i for i, l in enumerate(lines) if l.strip().lower() == "endheader")
    labels = lines[end + 1].split("\t")
    rows = [list(map(float, l.split())) for l in lines[end + 2:] if l.strip()]
    cols = {lab.strip(): [r[j] for r in rows] for j, lab in enumerate(labels)}
    return cols


def interp(t, ts, vs):
    if t <= ts[0]:
        return vs[0]
    if t >= ts[-1]:
        return vs[-1]
    lo, hi = 0, len(ts) - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if ts[mid] <= t:
            lo = mid
        else:
            hi = mid
    a = (t - ts[lo]) / (ts[hi] - ts[lo]) if ts[hi] > ts[lo] else 0.0
    return vs[lo] + a * (vs[hi] - vs[lo])


def rms(values):
    return math.sqrt(sum(v * v for v in values) / max(len(values), 1))


def mass_center(osim, body):
    text = open(osim).read()
    m = re.search(r'<Body name="%s">(.*?)</Body>' % re.escape(body), text, re.S)
    mc = re.search(r"<mass_center>([^<]*)</mass_center>", m.group(1))
    return [float(x) for x in mc.group(1).split()]


def mass_change(path):
    if not path or not os.path.exists(path):
        return None
    found = re.findall(r"Total mass change:\s*(\S+)", open(path).read())
    return float(found[-1]) if found else None


def main():
    msk, osim, name, body = sys.argv[1:5]
    logs = sys.argv[5:7] if len(sys.argv) > 6 else [None, None]
    f = lambda d, s: os.path.join(d, f"{name}_{s}")
    out = []
    mo = [m for m in os.listdir(msk) if m.endswith(".osim")]
    oo = [m for m in os.listdir(osim) if m.endswith(".osim")]
    if mo and oo:
        a, b = mass_center(os.path.join(msk, mo[0]), body), mass_center(os.path.join(osim, oo[0]), body)
        d = max(abs(x - y) for x, y in zip(a, b)) * 1000
        out.append(("adjusted %s mass centre" % body, f"{d:.3g} mm", d <= 1.0, "1 mm"))
    ma, mb = mass_change(logs[0]), mass_change(logs[1])
    if ma is not None and mb is not None:
        out.append(("total mass change", f"{abs(ma - mb):.3g} kg (msk {ma}, OpenSim {mb})", abs(ma - mb) <= 0.05, "0.05 kg"))
    pa, pb = read_sto(f(msk, "pErr.sto")), read_sto(f(osim, "pErr.sto"))
    q = read_sto(f(osim, "Kinematics_q.sto"))
    worst = (0.0, "")
    for col in pb:
        if col == "time" or col not in pa:
            continue
        diff = [interp(t, pa["time"], pa[col]) - v for t, v in zip(pb["time"], pb[col])]
        translational = col.endswith(("_tx", "_ty", "_tz"))
        scale = 1000.0 if translational else 180.0 / math.pi
        value = rms(diff) * scale
        unit = "mm" if translational else "deg"
        if not translational and value > worst[0]:
            worst = (value, col)
        out.append((f"pErr {col}", f"{value:.3g} {unit} RMS", translational or value <= 0.1, "0.1 deg"))
    fa, fb = read_sto(f(msk, "Actuation_force.sto")), read_sto(f(osim, "Actuation_force.sto"))
    for col in ["FX", "FY", "FZ", "MX", "MY", "MZ"]:
        diff = [interp(t, fa["time"], fa[col]) - v for t, v in zip(fb["time"], fb[col])]
        ref = rms(fb[col])
        pct = 100.0 * rms(diff) / ref if ref > 0 else 0.0
        out.append((f"residual {col}", f"{pct:.3g} % of OpenSim's RMS {ref:.4g}", pct <= 10.0, "10 %"))
    for label, value, ok, tol in out:
        print(f"{'pass' if ok else 'FAIL'}\t{label}\t{value}\t(tolerance {tol})")
    sys.exit(0 if all(o[2] for o in out) else 1)


if __name__ == "__main__":
    main()
