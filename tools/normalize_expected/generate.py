"""Expected values for crates/normalize, from SciPy, pingouin and NumPy.

Writes the fixed input data (CSV, small) and the expected statistics
(expected.json) into crates/normalize/tests/data/. Run once; the Rust tests
read the committed files and need no Python. See README.md.
"""

import json
import pathlib
import sys

import numpy as np
import pandas as pd
import pingouin as pg
import scipy
from scipy import optimize, stats

OUT = pathlib.Path(__file__).resolve().parents[2] / "crates" / "normalize" / "tests" / "data"
RNG = np.random.default_rng(20260905)


def write_csv(name, columns):
    """Write columns (dict label -> array) with 10 significant digits, then
    read them back so expected values come from exactly the stored numbers."""
    df = pd.DataFrame(columns)
    path = OUT / name
    df.to_csv(path, index=False, float_format="%.10g", lineterminator="\n")
    return pd.read_csv(path)


def pearson_block(x, y):
    r = stats.pearsonr(x, y)
    return {"r": float(r.statistic), "p": float(r.pvalue)}


def linregress_block(x, y):
    f = stats.linregress(x, y)
    return {
        "slope": float(f.slope),
        "intercept": float(f.intercept),
        "r": float(f.rvalue),
        "p": float(f.pvalue),
        "slope_stderr": float(f.stderr),
        "intercept_stderr": float(f.intercept_stderr),
    }


def polish_power(x, y, a, b):
    """Newton's method on the gradient of the sum of squares, in extended
    precision and in the decorrelated form y = c (x/g)^b (g the geometric
    mean of x). curve_fit stops on the objective, which is flat to rounding
    about 1e-9 (relative) from the optimum in a, because a and b are nearly
    collinear; this finds the stationary point to about 1e-15."""
    X = np.asarray(x, dtype=np.longdouble)
    Y = np.asarray(y, dtype=np.longdouble)
    lg = np.log(X).mean()
    L = np.log(X) - lg
    c = np.longdouble(a) * np.exp(np.longdouble(b) * lg)
    b = np.longdouble(b)
    for _ in range(50):
        ub = np.exp(b * L)
        r = Y - c * ub
        g1, g2 = -(r * ub).sum(), -(r * c * ub * L).sum()
        h11 = (ub * ub).sum()
        h12 = (c * ub * ub * L).sum() - (r * ub * L).sum()
        h22 = (c * c * ub * ub * L * L).sum() - (r * c * ub * L * L).sum()
        det = h11 * h22 - h12 * h12
        dc, db = -(h22 * g1 - h12 * g2) / det, -(h11 * g2 - h12 * g1) / det
        c, b = c + dc, b + db
    return float(c * np.exp(-b * lg)), float(b)


def power_block(x, y):
    lg = stats.linregress(np.log(x), np.log(y))
    p0 = [np.exp(lg.intercept), lg.slope]
    popt, pcov = optimize.curve_fit(
        lambda x, a, b: a * np.power(x, b), x, y, p0=p0,
        ftol=1e-15, xtol=1e-15, gtol=1e-15, maxfev=100000,
    )
    a, b = polish_power(x, y, popt[0], popt[1])
    assert abs(a / popt[0] - 1) < 1e-7 and abs(b - popt[1]) < 1e-7, "polish moved too far"
    resid = y - a * np.power(x, b)
    sse = float(resid @ resid)
    sst = float(((y - y.mean()) ** 2).sum())
    df = len(x) - 2
    fstat = (sst - sse) / (sse / df)
    return {
        "a": a,
        "b": b,
        "curve_fit_a": float(popt[0]),
        "curve_fit_b": float(popt[1]),
        "a_stderr": float(np.sqrt(pcov[0, 0])),
        "b_stderr": float(np.sqrt(pcov[1, 1])),
        "r_squared": 1.0 - sse / sst,
        "f": float(fstat),
        "p": float(stats.f.sf(fstat, 1, df)),
        "loglog_a": float(np.exp(lg.intercept)),
        "loglog_b": float(lg.slope),
        "loglog_r_squared": float(lg.rvalue ** 2),
        "loglog_p": float(lg.pvalue),
    }


def normalization_block(x, y, standing):
    lin = stats.linregress(x, y)
    pw = power_block(x, y)
    out = {"bwon_b": float(lin.intercept), "bwpcn_b": pw["b"], "bwpcn_loglog_b": pw["loglog_b"]}
    normalized = {
        "Raw": y,
        "BWDN": y / x,
        "SDN": y / standing,
        "BWON": (y - lin.intercept) / x,
        "BWPCN": y / np.power(x, pw["b"]),
        "BWPCN-loglog": y / np.power(x, pw["loglog_b"]),
    }
    for k, v in normalized.items():
        # SDN of the standing force itself is constant: N/A as in table C.1.
        out[k] = None if np.ptp(v) == 0.0 else pearson_block(x, v)
    return out


def trend_block(x, y):
    # y = a x by ordinary least squares without a constant.
    a = float(x @ y / (x @ x))
    resid = y - a * x
    sse = float(resid @ resid)
    df = len(x) - 1
    se = np.sqrt(sse / df / (x @ x))
    t = (a - 1.0) / se
    return {
        "slope": a,
        "slope_stderr": float(se),
        "t_vs_one": float(t),
        "p_vs_one": float(2.0 * stats.t.sf(abs(t), df)),
        "r_squared": 1.0 - sse / float(y @ y),
    }


def icc_block(wide):
    long = wide.reset_index().melt(id_vars="index", var_name="rater", value_name="rating")
    res = pg.intraclass_corr(data=long, targets="index", raters="rater", ratings="rating")
    row = res.set_index("Type").loc["ICC(A,1)"]
    # pingouin may round its CI95 column; recompute it unrounded from the
    # same McGraw-Wong formulas it uses, with SciPy's F quantiles.
    x = wide.to_numpy()
    n, k = x.shape
    grand = x.mean()
    msr = k * ((x.mean(axis=1) - grand) ** 2).sum() / (n - 1)
    msc = n * ((x.mean(axis=0) - grand) ** 2).sum() / (k - 1)
    sse = ((x - grand) ** 2).sum() - msr * (n - 1) - msc * (k - 1)
    mse = sse / ((n - 1) * (k - 1))
    icc = float(row["ICC"])
    fj = msc / mse
    c = n * (1 + (k - 1) * icc) - k * icc
    v = (n - 1) * (k - 1) * (k * icc * fj + c) ** 2 / ((n - 1) * k**2 * icc**2 * fj**2 + c**2)
    fu = stats.f.ppf(0.975, n - 1, v)
    fl = stats.f.ppf(0.975, v, n - 1)
    common = k * msc + (k * n - k - n) * mse
    lo = n * (msr - fu * mse) / (fu * common + n * msr)
    hi = n * (fl * msr - mse) / (common + n * fl * msr)
    ci = np.asarray(row["CI95"], dtype=float)
    return {
        "icc": icc,
        "f": float(row["F"]),
        "df1": float(row["df1"]),
        "df2": float(row["df2"]),
        "p": float(row["pval"]),
        "ci_low": float(lo),
        "ci_high": float(hi),
        "pingouin_ci95": [float(ci[0]), float(ci[1])],
    }


def xcorr_block(x, y):
    # MATLAB xcorr(x, y, 'coeff') = numpy.correlate(x, y, 'full') / sqrt(Ex Ey),
    # lags -(N-1) ... N-1.
    c = np.correlate(x, y, "full") / np.sqrt((x @ x) * (y @ y))
    n = len(x)
    k = int(np.argmax(np.abs(c)))
    return {"coefficients": c.tolist(), "peak": float(c[k]), "lag": k - (n - 1)}


def dtw_distance(x, y):
    # Plain dynamic programme, cost |x_i - y_j|, steps (1,0), (0,1), (1,1).
    n, m = len(x), len(y)
    d = np.full((n + 1, m + 1), np.inf)
    d[0, 0] = 0.0
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            d[i, j] = abs(x[i - 1] - y[j - 1]) + min(d[i - 1, j - 1], d[i - 1, j], d[i, j - 1])
    return float(d[n, m])


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    expected = {"versions": {"python": sys.version.split()[0], "numpy": np.__version__,
                             "scipy": scipy.__version__, "pandas": pd.__version__,
                             "pingouin": pg.__version__}}

    # Body weights 490..980 N (50..100 kg); forces of three kinds.
    bw = np.linspace(490.0, 980.0, 11)
    standing = 0.55 * bw + 120.0 + RNG.normal(0, 2.0, 11)
    linear = 2.1 * bw - 300.0 + RNG.normal(0, 6.0, 11)
    power = 0.31 * bw ** 1.21 + RNG.normal(0, 5.0, 11)
    weak = 400.0 + RNG.normal(0, 30.0, 11)
    d = write_csv("bodyweight.csv", {"bw": bw, "standing": standing, "linear": linear,
                                     "power": power, "weak": weak})
    x = d["bw"].to_numpy()
    expected["bodyweight"] = {}
    for col in ["standing", "linear", "power", "weak"]:
        y = d[col].to_numpy()
        expected["bodyweight"][col] = {
            "pearson": pearson_block(x, y),
            "linregress": linregress_block(x, y),
            "power": power_block(x, y),
            "normalization": normalization_block(x, y, d["standing"].to_numpy()),
        }

    # Small and awkward pairs for Pearson: n = 3, negative, near zero.
    pairs = write_csv("pairs.csv", {
        "x3": [1.0, 2.0, 4.0, np.nan, np.nan, np.nan, np.nan, np.nan],
        "y3": [2.0, 1.5, 7.0, np.nan, np.nan, np.nan, np.nan, np.nan],
        "x8": RNG.normal(10, 3, 8), "yneg": RNG.normal(0, 1, 8), "ynull": RNG.normal(5, 1, 8),
    })
    pairs["yneg"] = pairs["yneg"] - 0.8 * pairs["x8"]
    write_csv("pairs.csv", {c: pairs[c] for c in pairs.columns})
    pairs = pd.read_csv(OUT / "pairs.csv")
    x3 = pairs["x3"].dropna().to_numpy()
    y3 = pairs["y3"].dropna().to_numpy()
    x8 = pairs["x8"].to_numpy()
    expected["pairs"] = {
        "n3": {"pearson": pearson_block(x3, y3), "linregress": linregress_block(x3, y3)},
        "neg": {"pearson": pearson_block(x8, pairs["yneg"].to_numpy()),
                "linregress": linregress_block(x8, pairs["yneg"].to_numpy())},
        "null": {"pearson": pearson_block(x8, pairs["ynull"].to_numpy()),
                 "linregress": linregress_block(x8, pairs["ynull"].to_numpy())},
    }

    # ICC: 8 tasks (rows) rated by 5 approaches (columns), as in 4.4.1.
    base = RNG.uniform(2000, 4000, 8)
    icc_cols = {f"approach{j + 1}": base * (1 + 0.02 * j) + RNG.normal(0, 80, 8) for j in range(5)}
    wide = write_csv("icc.csv", icc_cols)
    expected["icc"] = icc_block(wide)

    # Trend y = a x (D-SI.7): approach 4 against approach 2 over a cycle.
    xt = 800 + 900 * np.sin(np.linspace(0, np.pi, 40)) ** 2
    yt = 1.06 * xt + RNG.normal(0, 15, 40)
    tr = write_csv("trend.csv", {"approach2": xt, "approach4": yt})
    expected["trend"] = trend_block(tr["approach2"].to_numpy(), tr["approach4"].to_numpy())

    # Cross-correlation of two 101-point curves.
    s = np.linspace(0, 1, 101)
    c1 = 1000 + 800 * np.exp(-((s - 0.45) / 0.15) ** 2)
    c2 = 950 + 700 * np.exp(-((s - 0.52) / 0.17) ** 2) + RNG.normal(0, 10, 101)
    xc = write_csv("xcorr.csv", {"implant": c1, "model": c2})
    expected["xcorr"] = xcorr_block(xc["implant"].to_numpy(), xc["model"].to_numpy())

    # DTW distance of two short curves of different lengths.
    expected["dtw"] = {"distance": dtw_distance(xc["implant"].to_numpy()[::3],
                                                xc["model"].to_numpy()[::2])}

    # Time normalization of an irregularly sampled signal to 101 points.
    t = np.sort(RNG.uniform(0.0, 2.0, 60))
    t[0], t[-1] = 0.0, 2.0
    y = np.sin(3 * t) + 0.3 * t
    tn = write_csv("timenorm.csv", {"time": t, "force": y})
    grid = np.linspace(0.25, 1.75, 101)
    expected["timenorm"] = {"start": 0.25, "end": 1.75,
                            "values": np.interp(grid, tn["time"], tn["force"]).tolist()}

    with open(OUT / "expected.json", "w") as f:
        json.dump(expected, f, indent=1, allow_nan=False)
        f.write("\n")


if __name__ == "__main__":
    main()
