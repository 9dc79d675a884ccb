//! The agreement as CSV (three tables: trend lines, ICC, table D.2) and as
//! one Markdown summary.

use std::fmt::Write as _;

use super::{Agreement, IccResult, SEGMENTS};

/// The numbers of one ICC row, in the ICC CSV's column order (`icc_a1`
/// to `icc_c1_ci_high`): ICC(A,1), its interval, F, df1, df2, p, tasks,
/// approaches, ICC(C,1) and its interval. The counts are small integers,
/// which an f64 prints as the integer does.
fn icc_numbers(r: &IccResult) -> [f64; 12] {
    let (i, c) = (&r.icc, &r.consistency);
    [
        i.icc, i.ci_low, i.ci_high, i.f, i.df1, i.df2, i.p, i.n as f64, i.k as f64, c.icc, c.ci[0],
        c.ci[1],
    ]
}

impl Agreement {
    /// The trend lines, one CSV row per task, joint, segment and y approach.
    pub fn trends_csv(&self) -> String {
        let mut s = String::from(
            "trial,joint,quantity,segment,x_approach,y_approach,n,slope,slope_ci_low,slope_ci_high,slope_stderr,t_vs_1,p_vs_1,r_squared_uncentred,differs_from_1\n",
        );
        let q = self.options.trend_quantity.name();
        for t in &self.trends {
            let r = &t.line.trend;
            let _ = writeln!(
                s,
                "{},{},{q},{},{},{},{},{},{},{},{},{},{},{},{}",
                t.trial,
                t.joint,
                t.segment.name(),
                t.x,
                t.y,
                r.n,
                r.slope,
                t.line.ci[0],
                t.line.ci[1],
                r.slope_stderr,
                r.t_vs_one,
                r.p_vs_one,
                r.r_squared,
                t.line.differs_from_one
            );
        }
        s
    }

    /// The ICCs, one CSV row per joint and statistic, then the per-task
    /// values they came from (`value_<trial>_a<approach>`).
    pub fn icc_csv(&self) -> String {
        let mut s = String::from(
            "joint,quantity,statistic,icc_a1,ci_low,ci_high,f,df1,df2,p,tasks,approaches,icc_c1,icc_c1_ci_low,icc_c1_ci_high",
        );
        for t in &self.trials {
            for a in &self.approaches {
                let _ = write!(s, ",value_{t}_a{a}");
            }
        }
        s.push('\n');
        let q = self.options.icc_quantity.name();
        for r in &self.icc {
            let _ = write!(s, "{},{q},{}", r.joint, r.statistic.name());
            for v in icc_numbers(r) {
                let _ = write!(s, ",{v}");
            }
            for v in r.values.iter().flatten() {
                let _ = write!(s, ",{v}");
            }
            s.push('\n');
        }
        s
    }

    /// Table D.2, one CSV row per task (`all` last), joint and segment.
    pub fn limits_csv(&self) -> String {
        let mut s = String::from(
            "trial,joint,quantity,segment,max_slope,approach,limit_N,adjusted_limit_N\n",
        );
        let q = self.options.trend_quantity.name();
        for l in &self.limits {
            let _ = writeln!(
                s,
                "{},{},{q},{},{},{},{},{}",
                l.trial.as_deref().unwrap_or("all"),
                l.joint,
                l.segment.name(),
                l.max_slope,
                l.approach,
                self.options.limit,
                l.adjusted_limit
            );
        }
        s
    }

    /// The three tables, rounded, as Markdown.
    pub fn to_markdown(&self) -> String {
        let o = &self.options;
        let list = |v: &[u8]| v.iter().map(u8::to_string).collect::<Vec<_>>().join(", ");
        let conf = 100.0 * (1.0 - o.alpha);
        let mut s = format!(
            "Agreement of approaches {} over {} tasks ({}), handling phase of each.\n\n",
            list(&self.approaches),
            self.trials.len(),
            self.trials.join(", ")
        );
        let _ = writeln!(
            s,
            "ICC(A,1) (two-way random effects, absolute agreement, single measure; McGraw and Wong 1996) of the frame maximum and the mean {} over the handling phase, tasks as subjects, approaches as raters, {conf:.0} % CI; ICC(C,1) is the consistency ICC (Shrout and Fleiss ICC(3,1)), blind to a constant offset between approaches:\n",
            o.icc_quantity.name()
        );
        s.push_str(
            "| joint | statistic | ICC(A,1) | CI | F (df1, df2) | p | ICC(C,1) (CI) |\n|---|---|---:|---:|---:|---:|---:|\n",
        );
        for r in &self.icc {
            let [icc, low, high, f, df1, df2, p, _, _, c, c_low, c_high] = icc_numbers(r);
            let _ = writeln!(
                s,
                "| {} | {} | {icc:.3} | {low:.3} to {high:.3} | {f:.1} ({df1}, {df2}) | {p:.2e} | {c:.3} ({c_low:.3} to {c_high:.3}) |",
                r.joint,
                r.statistic.name(),
            );
        }
        let _ = write!(s, "\n| task |");
        for r in &self.icc {
            let _ = write!(
                s,
                " {} {} (N), approach {} |",
                r.joint,
                r.statistic.name(),
                list(&self.approaches).replace(", ", " / ")
            );
        }
        s.push_str("\n|---|");
        s.push_str(&"---:|".repeat(self.icc.len()));
        s.push('\n');
        for (k, t) in self.trials.iter().enumerate() {
            let _ = write!(s, "| {t} |");
            for r in &self.icc {
                let cells: Vec<String> = r.values[k].iter().map(|v| format!("{v:.0}")).collect();
                let _ = write!(s, " {} |", cells.join(" / "));
            }
            s.push('\n');
        }
        let others: Vec<u8> = self
            .approaches
            .iter()
            .copied()
            .filter(|&a| a != o.reference)
            .collect();
        let _ = writeln!(
            s,
            "\nTrend lines y = a x (through the origin) of the {} of approach y on approach {} (x), per task, slope with its {conf:.0} % t interval (n - 1 df; the frames are serially correlated, so it is narrower than an honest one) and the uncentred R² = 1 - SSE / Σy² (the usual R² of a regression through the origin); * the interval excludes 1:\n",
            o.trend_quantity.name(),
            o.reference
        );
        s.push_str("| task | joint | segment | frames |");
        for a in &others {
            let _ = write!(s, " a, approach {a} (CI; R²) |");
        }
        s.push_str("\n|---|---|---|---:|");
        s.push_str(&"---:|".repeat(others.len()));
        s.push('\n');
        for t in &self.trials {
            for joint in &o.joints {
                for segment in SEGMENTS {
                    let row: Vec<_> = self
                        .trends
                        .iter()
                        .filter(|r| r.trial == *t && r.joint == *joint && r.segment == segment)
                        .collect();
                    let Some(first) = row.first() else { continue };
                    let _ = write!(
                        s,
                        "| {t} | {joint} | {} | {} |",
                        segment.name(),
                        first.line.trend.n
                    );
                    for r in &row {
                        let l = &r.line;
                        let _ = write!(
                            s,
                            " {:.3}{} ({:.3} to {:.3}; {:.4}) |",
                            l.trend.slope,
                            if l.differs_from_one { "*" } else { "" },
                            l.ci[0],
                            l.ci[1],
                            l.trend.r_squared
                        );
                    }
                    s.push('\n');
                }
            }
        }
        let _ = writeln!(
            s,
            "\nTable D.2: the largest slope a_max among approaches {} and the adjusted safe limit {:.0} N / a_max (N), {}:\n",
            list(&o.limit_approaches),
            o.limit,
            o.trend_quantity.name()
        );
        s.push_str("| task |");
        for joint in &o.joints {
            for segment in SEGMENTS {
                let _ = write!(s, " {joint} {} |", segment.name());
            }
        }
        s.push_str("\n|---|");
        s.push_str(&"---:|".repeat(o.joints.len() * SEGMENTS.len()));
        s.push('\n');
        let names: Vec<Option<&str>> = self
            .trials
            .iter()
            .map(|t| Some(t.as_str()))
            .chain([None])
            .collect();
        for name in names {
            let _ = write!(s, "| {} |", name.unwrap_or("all tasks"));
            for joint in &o.joints {
                for segment in SEGMENTS {
                    let cell = self
                        .limits
                        .iter()
                        .find(|l| {
                            l.trial.as_deref() == name && l.joint == *joint && l.segment == segment
                        })
                        .map(|l| {
                            format!(
                                "{:.3} (a{}) {:.0}",
                                l.max_slope, l.approach, l.adjusted_limit
                            )
                        })
                        .unwrap_or_else(|| "-".into());
                    let _ = write!(s, " {cell} |");
                }
            }
            s.push('\n');
        }
        s
    }
}
