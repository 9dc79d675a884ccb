"""Issue 22's acceptance 2 on the pipeline's trials: pelvis residual force
RMS after RRA against inverse dynamics', and RRA's kinematics against IK's.

Usage: python3 fixture_figures.py OUT TRIAL...

Reads, per trial, OUT/<trial>_residuals.sto (msk-id --residuals: the
pelvis translational generalized forces, which are ground-frame forces),
OUT/<trial>_rra/rra_Actuation_force.sto (FX, FY, FZ) and
OUT/<trial>_rra/rra_Kinematics_q.sto against OUT/<trial>_ik.mot.
The residual force RMS is the RMS of the force vector's magnitude over
each file's rows; the kinematics' RMS difference is over RRA's rows (IK
interpolated), the largest over rotational coordinates in degrees and
over translations in mm. Prints a markdown table; exits 1 when a trial
misses the acceptance (ratio above 0.5 or a rotation above 2 deg RMS).
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from compare import interp, read_sto  # noqa: E402

TRANSLATIONS = ("pelvis_tx", "pelvis_ty", "pelvis_tz")


def force_rms(cols, names):
    n = len(cols["time"])
    return math.sqrt(sum(sum(cols[c][i] ** 2 for c in names) for i in range(n)) / n)


def main():
    out, trials = sys.argv[1], sys.argv[2:]
    print("| trial | ID pelvis force RMS (N) | RRA FX-FZ RMS (N) | ratio | largest rotation RMS vs IK (deg) | largest translation RMS vs IK (mm) |")
    print("|---|---|---|---|---|---|")
    ok = True
    for t in trials:
        idr = read_sto(os.path.join(out, f"{t}_residuals.sto"))
        rra_dir = os.path.join(out, f"{t}_rra")
        act = read_sto(os.path.join(rra_dir, "rra_Actuation_force.sto"))
        q = read_sto(os.path.join(rra_dir, "rra_Kinematics_q.sto"))
        ik = read_sto(os.path.join(out, f"{t}_ik.mot"))
        before = force_rms(idr, ["pelvis_tx_force", "pelvis_ty_force", "pelvis_tz_force"])
        after = force_rms(act, ["FX", "FY", "FZ"])
        rot, tr = (0.0, ""), (0.0, "")
        for c in q:
            if c == "time" or c not in ik:
                continue
            d = [v - interp(tt, ik["time"], ik[c]) for tt, v in zip(q["time"], q[c])]
            r = math.sqrt(sum(x * x for x in d) / len(d))
            if c in TRANSLATIONS:
                tr = max(tr, (r * 1000.0, c))
            else:
                rot = max(rot, (r, c))
        ratio = after / before
        ok &= ratio <= 0.5 and rot[0] <= 2.0
        print(f"| {t} | {before:.2f} | {after:.2f} | {ratio:.3f} | {rot[0]:.3f} ({rot[1]}) | {tr[0]:.2f} ({tr[1]}) |")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
