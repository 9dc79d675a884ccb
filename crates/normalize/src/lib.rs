//! # msk-normalize: normalization and statistics of spinal loads
//!
//! The last stage of the chain: it reads the `.sto`/`.mot` files the other
//! stages write (joint reaction forces, body kinematics) or plain CSV, and
//! computes what chapters 4 to 6 of the thesis compute by hand in MATLAB
//! and SPSS.
//!
//! - [`timenorm`]: a curve to N points over a cycle (101 in 4.4.1, 601 in
//!   6.3.4.1), lifting and lowering halves, peaks, Eq. 4.11.
//! - [`bodyweight`]: BWDN, SDN, BWON, BWPCN (5.3.2, C-SI.1) and the success
//!   test (Pearson r with body weight, successful when p >= 0.05).
//! - [`apply`]: one technique applied to the columns of a table (what
//!   `msk-normalize apply` runs).
//! - [`fit`]: the power curve y = a x^b by nonlinear least squares and by
//!   the log-log method.
//! - [`table`]: the BWON offset b against trunk flexion, with table D.1
//!   built in (D-SI.4), interpolated per instant of a dynamic trial.
//! - [`stats`]: Pearson r and p, linear regression, y = a x trends with
//!   the slope tested against 1 and the uncertainty limit of D-SI.7.
//! - [`icc`]: ICC(A,1) with its 95 % interval (McGraw and Wong 1996).
//! - [`xcorr`]: normalized cross-correlation as MATLAB's `xcorr(.., 'coeff')`.
//! - [`dtw`]: dynamic time warping and DTW averaging of curves (6.3.4.2).
//! - [`io`]: tables from CSV and (via [`storage`], the model crate's reader)
//!   `.sto`/`.mot`; atomic writes.
//! - [`special`]: t and F p-values and the F quantile (thin `statrs` wrappers).
//!
//! What it writes: CSV or `.sto` tables, a short Markdown report and SVG
//! plots (via the binary `msk-normalize`).
//!
//! What it assumes: body weights in newtons when table D.1 is used (the
//! thesis's 490 to 980 N), curves of one cycle already cut at 0 % and
//! 100 % (the cycle detection of 6.3.4.1 belongs to `ehfm`), equal-length
//! curves for DTW averaging and cross-correlation.
//!
//! What it does not do: compute spinal forces or trunk flexion (JRA and
//! body kinematics do), detect motion cycles, or test residuals for
//! normality (the Kolmogorov-Smirnov check of 5.4).

pub mod apply;
pub mod bodyweight;
pub mod dtw;
pub mod error;
pub mod fit;
pub mod icc;
pub mod io;
pub mod plot;
pub mod report;
pub mod special;
pub mod stats;
pub mod storage;
pub mod table;
pub mod timenorm;
pub mod xcorr;

pub use error::{NormalizeError, Result};
