//! The estimators of the report (docs/statistics.md), beside the tests of [`super`]: the
//! Vargha–Delaney effect size `A12 = P(X < Y) + 0.5 P(X = Y)` and its magnitude, the
//! Hodges–Lehmann estimate `median_{i <= j} (d_i + d_j) / 2`, quantiles by linear interpolation
//! `x_(lo) + (h - lo)(x_(lo+1) - x_(lo))`, `h = (n - 1) p`, with the five-number [`Summary`], the
//! percentile bootstrap interval of the median (seeded, so a report regenerates byte for byte),
//! and COCO's expected running time `ERT = (sum of evaluations to the target or to the end) /
//! successes` with the empirical distribution of hitting times.
//!
//! Everything here is deterministic; each function states its formula and where it comes from.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Seed of the bootstrap generator (a `ChaCha8Rng`): fixed so a report regenerates byte for byte.
pub const BOOTSTRAP_SEED: u64 = 2018;

/// Bootstrap resamples for [`bootstrap_median_ci`].
pub const BOOTSTRAP_RESAMPLES: usize = 10_000;

/// Vargha–Delaney `A12` for "lower is better": the probability that a run of `x` beats a run of
/// `y`, `A12 = P(X < Y) + 0.5 P(X = Y)`, counted over all `n1 n2` pairs (Vargha & Delaney 2000,
/// J. Educ. Behav. Stat. 25:101–132, with the inequality turned so that small values win).
///
/// `A12 > 0.5` means `x` tends to be lower (better) than `y`; `0.5` is no difference. `None` when a
/// sample is empty.
pub fn a12_lower_better(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.is_empty() || y.is_empty() {
        return None;
    }
    let mut wins = 0.0;
    for a in x {
        for b in y {
            if a < b {
                wins += 1.0;
            } else if a == b {
                wins += 0.5;
            }
        }
    }
    Some(wins / (x.len() * y.len()) as f64)
}

/// The Hodges–Lehmann estimate of the location of paired differences (Hollander & Wolfe §3.2):
/// the median of the `n(n+1)/2` Walsh averages `(d_i + d_j) / 2`, `i <= j`. The estimate that goes
/// with the signed-rank test: negative when `x` tends to be lower. `NaN` when empty.
pub fn hodges_lehmann(differences: &[f64]) -> f64 {
    let mut walsh = Vec::with_capacity(differences.len() * (differences.len() + 1) / 2);
    for (i, a) in differences.iter().enumerate() {
        for b in &differences[i..] {
            walsh.push(0.5 * (a + b));
        }
    }
    median(&walsh)
}

/// Magnitude of an `A12` (Vargha & Delaney 2000), symmetric around 0.5: with
/// `m = max(A, 1 - A)` (rounded to 9 decimals so that `A` and `1 - A` always agree),
/// `negligible` if `m < 0.56`, `small` if `m < 0.64`, `medium` if `m < 0.71`, else `large`.
pub fn a12_magnitude(a12: f64) -> &'static str {
    let m = (a12.max(1.0 - a12) * 1e9).round() / 1e9;
    if m < 0.56 {
        "negligible"
    } else if m < 0.64 {
        "small"
    } else if m < 0.71 {
        "medium"
    } else {
        "large"
    }
}

/// Sample quantile of `sorted` (ascending, non-empty) at probability `p`, Hyndman & Fan (1996)
/// type 7 (R's and numpy's default): `h = (n - 1) p`,
/// `Q(p) = x_(floor h) + (h - floor h)(x_(floor h + 1) - x_(floor h))`, 0-based. `NaN` when empty.
pub fn quantile_sorted(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = (sorted.len() - 1) as f64 * p.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// `values` sorted ascending by `total_cmp`.
pub fn sorted(values: &[f64]) -> Vec<f64> {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    v
}

/// Median (type 7 at 0.5, the usual midpoint median).
pub fn median(values: &[f64]) -> f64 {
    quantile_sorted(&sorted(values), 0.5)
}

/// Order statistics of a sample: min, type-7 quartiles, median, max.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// Sample size.
    pub n: usize,
    /// Smallest value.
    pub min: f64,
    /// First quartile (type 7).
    pub q1: f64,
    /// Median.
    pub median: f64,
    /// Third quartile (type 7).
    pub q3: f64,
    /// Largest value.
    pub max: f64,
}

impl Summary {
    /// The order statistics of `values` (all `NaN` when empty).
    pub fn of(values: &[f64]) -> Summary {
        let s = sorted(values);
        Summary {
            n: s.len(),
            min: s.first().copied().unwrap_or(f64::NAN),
            q1: quantile_sorted(&s, 0.25),
            median: quantile_sorted(&s, 0.5),
            q3: quantile_sorted(&s, 0.75),
            max: s.last().copied().unwrap_or(f64::NAN),
        }
    }

    /// Interquartile range `Q3 - Q1`.
    pub fn iqr(&self) -> f64 {
        self.q3 - self.q1
    }
}

/// Percentile bootstrap 95 % confidence interval of the median (Efron & Tibshirani 1993,
/// *An Introduction to the Bootstrap*, §13.3): [`BOOTSTRAP_RESAMPLES`] resamples of size `n` drawn
/// with replacement by a `ChaCha8Rng` seeded with [`BOOTSTRAP_SEED`] (the same seed for every
/// sample, so one interval does not depend on which others were computed); the interval is the
/// type-7 2.5 % and 97.5 % quantiles of the resampled medians. `(NaN, NaN)` when empty.
pub fn bootstrap_median_ci(values: &[f64]) -> (f64, f64) {
    bootstrap_median_ci_with(values, BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED)
}

/// [`bootstrap_median_ci`] with an explicit number of resamples and seed.
pub fn bootstrap_median_ci_with(values: &[f64], resamples: usize, seed: u64) -> (f64, f64) {
    if values.is_empty() || resamples == 0 {
        return (f64::NAN, f64::NAN);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = values.len();
    let mut sample = vec![0.0; n];
    let mut medians = Vec::with_capacity(resamples);
    for _ in 0..resamples {
        for slot in sample.iter_mut() {
            *slot = values[rng.random_range(0..n)];
        }
        sample.sort_by(f64::total_cmp);
        medians.push(quantile_sorted(&sample, 0.5));
    }
    medians.sort_by(f64::total_cmp);
    (
        quantile_sorted(&medians, 0.025),
        quantile_sorted(&medians, 0.975),
    )
}

/// One run as the expected running time sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attempt {
    /// Evaluations used when the target was first reached, or `None` if it never was.
    pub hit: Option<u64>,
    /// Evaluations the run used in all.
    pub evaluations: u64,
}

/// Expected running time (ERT, COCO's "average running time" aRT; Hansen et al., "COCO: performance
/// assessment", arXiv:1605.03560, §5; Price 1997): the evaluations of all runs until they hit the
/// target (successful runs) or stopped (unsuccessful runs), summed, over the number of successes:
/// `ERT = (sum_{succ} hit_i + sum_{fail} evaluations_i) / #succ`; `+inf` with no success.
pub fn ert(attempts: &[Attempt]) -> f64 {
    let successes = attempts.iter().filter(|a| a.hit.is_some()).count();
    if successes == 0 {
        return f64::INFINITY;
    }
    let spent: u64 = attempts
        .iter()
        .map(|a| a.hit.unwrap_or(a.evaluations))
        .sum();
    spent as f64 / successes as f64
}

/// Fraction of `(run, target)` pairs hit within `budget` evaluations: one point of COCO's
/// empirical cumulative distribution of runtimes (Hansen et al. 2016, §6). `hits` lists, for
/// every pair, its hitting time or `None`.
pub fn ecdf_at(hits: &[Option<u64>], budget: f64) -> f64 {
    if hits.is_empty() {
        return 0.0;
    }
    let reached = hits
        .iter()
        .filter(|h| h.is_some_and(|e| e as f64 <= budget))
        .count();
    reached as f64 / hits.len() as f64
}
