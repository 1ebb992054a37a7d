//! Helpers shared by the Enskog DSMC integration tests.
#![allow(dead_code)]

use granseg_analysis::profile::{BlockProfile, field};
use granseg_analysis::stats::block_mean;

/// Mean and standard error of block values ([`block_mean`]).
pub fn mean_err(xs: &[f64]) -> (f64, f64) {
    let e = block_mean(xs).expect("at least two finite block values");
    (e.value, e.error)
}

/// Per-block bulk and near-wall means of `n0/n` (normalised by the global
/// ratio) and bulk `T0/T`.
pub fn impurity_stats(b: &BlockProfile, y: &[f64], h: f64) -> (f64, f64, f64) {
    let n = &b.fields[field::N];
    let n0 = &b.fields[&field::impurity(0, field::N0)];
    let t = &b.fields[field::T];
    let t0 = &b.fields[&field::impurity(0, field::T0)];
    let tot: f64 = n.iter().sum::<f64>() / n0.iter().sum::<f64>();
    let (mut bulk, mut nb, mut outer, mut no, mut tr, mut nt) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for c in 0..y.len() {
        let r = n0[c] / n[c] * tot;
        if y[c].abs() < 0.25 * h {
            bulk += r;
            nb += 1.0;
            tr += t0[c] / t[c];
            nt += 1.0;
        } else {
            outer += r;
            no += 1.0;
        }
    }
    (bulk / nb, outer / no, tr / nt)
}
