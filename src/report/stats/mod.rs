//! Hand-written statistics for comparing solvers: rank tests with their permutation
//! distributions, Holm's correction, the Vargha–Delaney effect size, the Hodges–Lehmann estimate,
//! Friedman's test, order statistics with a seeded bootstrap, and COCO's ERT; and the tie rule at
//! a stated resolution.
//!
//! The rank tests (signed-rank, Mann–Whitney) take their p-values from the permutation
//! distribution of their statistic given the observed tie classes (Hollander & Wolfe,
//! *Nonparametric Statistical Methods*, 2nd ed., §3.1 and §4.1, the conditional tests "with ties";
//! Lehmann, *Nonparametrics*, 1975, §1.4) whenever a tie or a zero difference exists or a sample is
//! small (fewer than [`PERMUTATION_BELOW_N`]); the normal approximation only for large untied
//! samples. Both statistics are sums of midranks over a random selection of the observations — a
//! random sign per difference, or a random subset of the pooled sample — so with the midranks
//! doubled (integers) the complete distribution is counted by dynamic programming over the
//! attainable sums (the shift algorithm, Streitberg & Röhmel 1986, *Statistical Software
//! Newsletter* 12:10–17): every one of the `2^n` sign patterns, or the `C(N, n1)` subsets, counted
//! once, exactly. When that table would exceed [`ENUMERATION_LIMIT`] cell updates, a seeded Monte
//! Carlo estimate over [`PERMUTATION_RESAMPLES`] draws takes its place, with its standard error.
//! Every test also gives its smallest attainable p-value (Tarone 1990, "A modified Bonferroni
//! method for discrete data", *Biometrics* 46:515–522): with few untied observations no outcome
//! can reach a significance level, and the report says so instead of reading "no difference".
//!
//! (Hand-written rather than from `statrs`: that crate has the distributions but none of the rank
//! tests, and the few closed forms needed here are short and checked against scipy.)
//!
//! Everything here is deterministic: no hashing, no OS randomness, ties broken by value or by
//! input order, every generator seeded with a fixed seed. Each function states its formula and
//! where it comes from, so that a reader can check a number in `summary.md` by hand.
//!
//! This file holds the tie rule and the tests; the estimators (`A12`, Hodges–Lehmann, quantiles,
//! the bootstrap, ERT) are [`estimators`], re-exported here.

mod estimators;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub use estimators::{
    Attempt, BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED, Summary, a12_lower_better, a12_magnitude,
    bootstrap_median_ci, bootstrap_median_ci_with, ecdf_at, ert, hodges_lehmann, median,
    quantile_sorted, sorted,
};

/// Below this many observations (nonzero differences for the signed-rank test; in each sample for
/// Mann–Whitney) a rank test's p-value comes from its permutation distribution even without ties:
/// R's `wilcox.test` rule (`exact <- n < 50`; scipy's `method = "auto"` still enumerates at
/// `n = 50`). From this size on, untied samples take the normal approximation; a tie or a zero
/// difference takes the permutation distribution at any size.
pub const PERMUTATION_BELOW_N: usize = 50;

/// The complete permutation distribution is counted when its dynamic-programming table takes at
/// most this many cell updates (about 0.1 s); beyond, the Monte Carlo estimate. (A signed-rank test
/// of `n` differences costs about `n^3`, so every `n` up to 300; Mann–Whitney of `n1` against `n2`
/// about `N^2 n1 min(n1, n2)` with `N = n1 + n2`, so 30 against 30 costs 6.6e6.)
pub const ENUMERATION_LIMIT: usize = 50_000_000;

/// Draws of the Monte Carlo permutation p-value (standard error at most 0.0016, at p = 0.5).
pub const PERMUTATION_RESAMPLES: usize = 100_000;

/// Seed of the Monte Carlo permutation generator (a `ChaCha8Rng`), the same for every test, so
/// that one p-value does not depend on which others were computed and a report regenerates byte
/// for byte.
pub const PERMUTATION_SEED: u64 = 2018;

/// The resolution at which two scores are told apart: `a` and `b` tie when
/// `|a - b| <= absolute + relative * max(|a|, |b|)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolution {
    /// Absolute part (in the unit of the scores).
    pub absolute: f64,
    /// Relative part.
    pub relative: f64,
}

impl Resolution {
    /// Exact comparison: only equal values tie.
    pub const EXACT: Resolution = Resolution {
        absolute: 0.0,
        relative: 0.0,
    };

    /// True when `a` and `b` cannot be told apart.
    pub fn ties(&self, a: f64, b: f64) -> bool {
        a == b || (a - b).abs() <= self.absolute + self.relative * a.abs().max(b.abs())
    }
}

/// `values` with every tie class replaced by its smallest member, so that the tests below, which
/// tie equal values, tie values within `resolution`. A tie class is single-linkage: sorted, each
/// value within the resolution of the one before it joins its class (so a class is separated from
/// the next by a gap larger than the resolution, whatever the input order).
pub fn resolve(values: &[f64], resolution: Resolution) -> Vec<f64> {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&i, &j| values[i].total_cmp(&values[j]).then(i.cmp(&j)));
    let mut out = values.to_vec();
    let mut class = f64::NAN;
    let mut previous = f64::NAN;
    for &i in &order {
        let v = values[i];
        if previous.is_nan() || !resolution.ties(previous, v) {
            class = v;
        }
        out[i] = class;
        previous = v;
    }
    out
}

/// The paired differences `x_i - y_i` with those within `resolution` of zero (that is, `x_i` and
/// `y_i` tie) set to zero and the magnitudes of the rest resolved (see [`resolve`]) at the
/// absolute part of `resolution`, keeping their signs.
pub fn resolved_differences(x: &[f64], y: &[f64], resolution: Resolution) -> Vec<f64> {
    let d: Vec<f64> = x
        .iter()
        .zip(y)
        .map(|(a, b)| if resolution.ties(*a, *b) { 0.0 } else { a - b })
        .collect();
    let magnitudes: Vec<f64> = d.iter().map(|v| v.abs()).collect();
    let absolute = Resolution {
        absolute: resolution.absolute,
        relative: 0.0,
    };
    resolve(&magnitudes, absolute)
        .into_iter()
        .zip(&d)
        .map(|(m, v)| if *v == 0.0 { 0.0 } else { m.copysign(*v) })
        .collect()
}

/// The complementary error function `erfc(x) = 2/sqrt(pi) int_x^inf exp(-t^2) dt`, to about
/// 1e-15 relative accuracy.
///
/// For `|x| < 2` the everywhere-positive series
/// `erf(x) = 2/sqrt(pi) exp(-x^2) sum_n 2^n x^(2n+1) / (1*3*...*(2n+1))` (Abramowitz & Stegun
/// 7.1.6); for `x >= 2` Laplace's continued fraction
/// `erfc(x) = exp(-x^2)/sqrt(pi) * 1/(x + (1/2)/(x + 1/(x + (3/2)/(x + ...))))` (A&S 7.1.14),
/// evaluated backwards from a fixed depth; `erfc(-x) = 2 - erfc(x)`.
pub fn erfc(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x < 0.0 {
        return 2.0 - erfc(-x);
    }
    if x < 2.0 {
        let x2 = x * x;
        let mut term = x;
        let mut sum = x;
        let mut n = 0.0;
        while term > 1e-17 * sum {
            n += 1.0;
            term *= 2.0 * x2 / (2.0 * n + 1.0);
            sum += term;
        }
        let erf = 2.0 / std::f64::consts::PI.sqrt() * (-x2).exp() * sum;
        return 1.0 - erf;
    }
    if x > 27.0 {
        return 0.0;
    }
    let mut fraction = x;
    for k in (1..=200).rev() {
        fraction = x + (k as f64 / 2.0) / fraction;
    }
    (-x * x).exp() / (std::f64::consts::PI.sqrt() * fraction)
}

/// Upper tail of the standard normal distribution, `Q(z) = 1 - Phi(z) = erfc(z / sqrt 2) / 2`.
pub fn normal_sf(z: f64) -> f64 {
    0.5 * erfc(z / std::f64::consts::SQRT_2)
}

/// Two-sided normal p-value `2 Q(|z|)`, capped at 1.
fn two_sided(z: f64) -> f64 {
    (2.0 * normal_sf(z.abs())).min(1.0)
}

/// Midranks (1-based, ties get the average of the ranks they span) of `values`, and the tie
/// term `sum_g (t_g^3 - t_g)` over groups of `t_g` equal values, used by both rank tests.
pub fn midranks(values: &[f64]) -> (Vec<f64>, f64) {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&i, &j| values[i].total_cmp(&values[j]).then(i.cmp(&j)));
    let mut ranks = vec![0.0; values.len()];
    let mut ties = 0.0;
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && values[order[end]] == values[order[start]] {
            end += 1;
        }
        // Positions start..end (0-based) hold ranks start+1..=end; their mean is (start+1+end)/2.
        let rank = (start + 1 + end) as f64 / 2.0;
        for &k in &order[start..end] {
            ranks[k] = rank;
        }
        let t = (end - start) as f64;
        ties += t * t * t - t;
        start = end;
    }
    (ranks, ties)
}

/// How a rank test's p-value was computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PMethod {
    /// The complete permutation distribution, every arrangement counted.
    Exact,
    /// A Monte Carlo estimate over [`PERMUTATION_RESAMPLES`] seeded arrangements, with the
    /// standard error of the estimate.
    MonteCarlo {
        /// `2 sqrt(q (1 - q) / R)`, `q` the estimated smaller tail, `R` the draws.
        standard_error: f64,
    },
    /// The normal approximation with tie and continuity corrections (large untied samples).
    Normal,
}

impl PMethod {
    /// The CSV spelling: `exact`, `monte_carlo`, `normal`.
    pub fn as_str(self) -> &'static str {
        match self {
            PMethod::Exact => "exact",
            PMethod::MonteCarlo { .. } => "monte_carlo",
            PMethod::Normal => "normal",
        }
    }

    /// The Monte Carlo standard error, if the p-value is an estimate.
    pub fn standard_error(self) -> Option<f64> {
        match self {
            PMethod::MonteCarlo { standard_error } => Some(standard_error),
            _ => None,
        }
    }
}

/// The null distribution of a rank statistic `T = sum_{i selected} w_i` with integer weights `w_i`
/// (the doubled midranks, so that half ranks stay integers).
#[derive(Debug, Clone, Copy)]
enum Null<'a> {
    /// Each observation selected independently with probability 1/2: the random signs of the
    /// signed-rank test (each pair's order swapped or not).
    Signs(&'a [u64]),
    /// A uniformly random subset of `size` of the observations: the random labels of the
    /// rank-sum test (which pooled runs are the first sample's).
    Subsets(&'a [u64], usize),
}

impl Null<'_> {
    /// The largest attainable `T`.
    fn max(&self) -> u64 {
        match *self {
            Null::Signs(w) => w.iter().sum(),
            Null::Subsets(w, size) => {
                let mut sorted = w.to_vec();
                sorted.sort_unstable_by(|a, b| b.cmp(a));
                sorted[..size].iter().sum()
            }
        }
    }

    /// Cell updates of the complete count: `n (max + 1)` for signs, `N size (max + 1)` for subsets.
    fn cost(&self) -> usize {
        let cells = self.max() as usize + 1;
        match *self {
            Null::Signs(w) => w.len().saturating_mul(cells),
            Null::Subsets(w, size) => w.len().saturating_mul(size).saturating_mul(cells),
        }
    }

    /// `P(T = s)` for `s = 0..=max`, by dynamic programming over the observations. Signs:
    /// `P_i(s) = (P_{i-1}(s) + P_{i-1}(s - w_i)) / 2`. Subsets: `c_i(k, s) = c_{i-1}(k, s) +
    /// c_{i-1}(k - 1, s - w_i)` counts the `k`-subsets of the first `i` observations summing to `s`;
    /// `P(T = s) = c_N(size, s) / C(N, size)`.
    fn distribution(&self) -> Vec<f64> {
        let max = self.max() as usize;
        match *self {
            Null::Signs(weights) => {
                let mut p = vec![0.0; max + 1];
                p[0] = 1.0;
                for &w in weights {
                    let w = w as usize;
                    for s in (0..=max).rev() {
                        let shifted = if s >= w { p[s - w] } else { 0.0 };
                        p[s] = 0.5 * (p[s] + shifted);
                    }
                }
                p
            }
            Null::Subsets(weights, size) => {
                let stride = max + 1;
                let mut c = vec![0.0; (size + 1) * stride];
                c[0] = 1.0;
                for (i, &w) in weights.iter().enumerate() {
                    let w = w as usize;
                    for k in (1..=size.min(i + 1)).rev() {
                        for s in (w..=max).rev() {
                            c[k * stride + s] += c[(k - 1) * stride + s - w];
                        }
                    }
                }
                let counts = &c[size * stride..];
                let all: f64 = counts.iter().sum();
                counts.iter().map(|n| n / all).collect()
            }
        }
    }

    /// One draw of `T` under the null: a fair coin per observation, or `size` observations drawn
    /// without replacement (a partial Fisher–Yates shuffle of `order`, which holds `0..N`).
    fn draw(&self, rng: &mut ChaCha8Rng, order: &mut [usize]) -> u64 {
        match *self {
            Null::Signs(weights) => weights.iter().filter(|_| rng.random::<bool>()).sum(),
            Null::Subsets(weights, size) => {
                let n = weights.len();
                let mut t = 0;
                for i in 0..size {
                    let j = rng.random_range(i..n);
                    order.swap(i, j);
                    t += weights[order[i]];
                }
                t
            }
        }
    }

    /// The smallest two-sided p-value any arrangement gives, `min(1, 2 min(P(T = min T),
    /// P(T = max T)))` (every other `t` has both tails at least as large). Signs: only the all-minus
    /// and all-plus patterns reach the extremes, `2 * 2^-n`. Subsets: the extreme sums take the
    /// `size` smallest (largest) observations, wholly from each tie class but the last one reached,
    /// of whose `t` members any `k` may be taken: `P = C(t, k) / C(N, size)`.
    fn min_attainable_p(&self) -> f64 {
        match *self {
            Null::Signs(weights) => (2.0 * 0.5f64.powi(weights.len() as i32)).min(1.0),
            Null::Subsets(weights, size) => {
                let mut sorted = weights.to_vec();
                sorted.sort_unstable();
                let mut classes: Vec<usize> = Vec::new();
                for (i, w) in sorted.iter().enumerate() {
                    if i > 0 && sorted[i - 1] == *w {
                        *classes.last_mut().expect("a class was opened") += 1;
                    } else {
                        classes.push(1);
                    }
                }
                let extreme = |classes: &mut dyn Iterator<Item = &usize>| {
                    let mut left = size;
                    let mut ln_ways = 0.0;
                    for &t in classes {
                        if left == 0 {
                            break;
                        }
                        let k = left.min(t);
                        ln_ways += ln_choose(t, k);
                        left -= k;
                    }
                    (ln_ways - ln_choose(weights.len(), size)).exp()
                };
                let low = extreme(&mut classes.iter());
                let high = extreme(&mut classes.iter().rev());
                (2.0 * low.min(high)).min(1.0)
            }
        }
    }
}

/// `ln C(n, k) = sum_{i=1..k} ln((n - k + i) / i)`.
fn ln_choose(n: usize, k: usize) -> f64 {
    (1..=k).map(|i| ((n - k + i) as f64 / i as f64).ln()).sum()
}

/// The two-sided permutation p-value of `observed` under `null`:
/// `p = min(1, 2 min(P(T <= t), P(T >= t)))` (scipy's `permutation_test`, `alternative =
/// "two-sided"`). Counted completely when [`Null::cost`] is at most `enumeration_limit`; otherwise
/// estimated from [`PERMUTATION_RESAMPLES`] draws of a `ChaCha8Rng` seeded with
/// [`PERMUTATION_SEED`], each tail as `q = (1 + #{T* in the tail}) / (R + 1)` (Phipson & Smyth 2010,
/// "Permutation p-values should never be zero", *Stat. Appl. Genet. Mol. Biol.* 9(1):39; scipy's
/// randomized p), `p = min(1, 2 min(q_low, q_high))`, standard error `2 sqrt(q (1 - q) / R)` for the
/// smaller `q`.
fn permutation_p(null: Null<'_>, observed: u64, enumeration_limit: usize) -> (f64, PMethod) {
    if null.cost() <= enumeration_limit {
        let p = null.distribution();
        let t = (observed as usize).min(p.len() - 1);
        let lower: f64 = p[..=t].iter().sum();
        let upper: f64 = p[t..].iter().sum();
        return ((2.0 * lower.min(upper)).min(1.0), PMethod::Exact);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(PERMUTATION_SEED);
    let n = match null {
        Null::Signs(w) | Null::Subsets(w, _) => w.len(),
    };
    let mut order: Vec<usize> = (0..n).collect();
    let (mut lower, mut upper) = (0usize, 0usize);
    for _ in 0..PERMUTATION_RESAMPLES {
        let t = null.draw(&mut rng, &mut order);
        lower += usize::from(t <= observed);
        upper += usize::from(t >= observed);
    }
    let r = PERMUTATION_RESAMPLES as f64;
    let q = (1 + lower.min(upper)) as f64 / (r + 1.0);
    let standard_error = 2.0 * (q * (1.0 - q) / r).sqrt();
    ((2.0 * q).min(1.0), PMethod::MonteCarlo { standard_error })
}

/// Midranks doubled (`2 r_i`, integers: a midrank is a multiple of 1/2), the weights of [`Null`].
fn doubled(ranks: &[f64]) -> Vec<u64> {
    ranks.iter().map(|r| (2.0 * r).round() as u64).collect()
}

/// The result of [`wilcoxon_signed_rank`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wilcoxon {
    /// `V = W+`, the sum of the ranks of the positive differences `x - y` (R's `V`).
    pub w_plus: f64,
    /// `W- = n(n+1)/2 - W+`.
    pub w_minus: f64,
    /// `W = min(W+, W-)` (scipy's two-sided statistic).
    pub statistic: f64,
    /// Number of nonzero differences used.
    pub n: usize,
    /// Number of zero differences dropped.
    pub zeros: usize,
    /// Normal score with tie and continuity corrections (0 when the variance is 0).
    pub z: f64,
    /// Two-sided p-value of the normal approximation.
    pub p_normal: f64,
    /// The p-value reported: the permutation one when there are ties or zeros or
    /// `n <` [`PERMUTATION_BELOW_N`], else the normal one.
    pub p: f64,
    /// How `p` was computed.
    pub method: PMethod,
    /// The smallest two-sided p-value any sign pattern of these differences gives: `2^(1 - n)`
    /// (1 without a nonzero difference).
    pub min_attainable_p: f64,
}

/// Wilcoxon signed-rank test of paired samples `x[i]`, `y[i]`, two-sided (Wilcoxon 1945;
/// Hollander & Wolfe, *Nonparametric Statistical Methods*, 2nd ed., §3.1).
///
/// `d_i = x_i - y_i`; zero differences are dropped (Wilcoxon's convention, scipy's
/// `zero_method = "wilcox"`, R's default), leaving `n`. The `|d_i|` get midranks `r_i`;
/// `W+ = sum_{d_i > 0} r_i`. Under H0 every sign pattern of the `d_i` is equally likely (each pair's
/// order is exchangeable), which with the midranks held fixed is the conditional null
/// distribution of `W+` given the ties; `p = min(1, 2 min(P(W+ <= w), P(W+ >= w)))` from it
/// (`Null::Signs`, counted completely or estimated, see the module docs). That p is reported
/// when there are tied magnitudes or zero differences, or `n <` [`PERMUTATION_BELOW_N`] (without
/// ties it is the classical exact test). Otherwise the normal approximation: `E[W+] = n(n+1)/4`,
/// `Var[W+] = n(n+1)(2n+1)/24 - sum_g (t_g^3 - t_g)/48`,
/// `z = (W+ - E - 0.5 sgn(W+ - E)) / sqrt(Var)` (continuity correction, never past 0),
/// `p = 2 Q(|z|)`; it is computed always, as `p_normal`.
///
/// Returns `None` when the slices differ in length or are empty.
pub fn wilcoxon_signed_rank(x: &[f64], y: &[f64]) -> Option<Wilcoxon> {
    if x.len() != y.len() || x.is_empty() {
        return None;
    }
    let differences: Vec<f64> = x.iter().zip(y).map(|(a, b)| a - b).collect();
    wilcoxon_of_differences(&differences)
}

/// [`wilcoxon_signed_rank`] with scores compared at `resolution`: pairs that tie are zero
/// differences (dropped), and differences whose magnitudes tie get midranks
/// ([`resolved_differences`]).
pub fn wilcoxon_signed_rank_at(x: &[f64], y: &[f64], resolution: Resolution) -> Option<Wilcoxon> {
    if x.len() != y.len() || x.is_empty() {
        return None;
    }
    wilcoxon_of_differences(&resolved_differences(x, y, resolution))
}

/// The signed-rank test of the differences `d_i` (see [`wilcoxon_signed_rank`]).
pub fn wilcoxon_of_differences(differences: &[f64]) -> Option<Wilcoxon> {
    wilcoxon_of_differences_with(differences, ENUMERATION_LIMIT)
}

/// [`wilcoxon_of_differences`] with the permutation distribution counted completely only up to
/// `enumeration_limit` cell updates (0: always the Monte Carlo estimate).
pub fn wilcoxon_of_differences_with(
    differences: &[f64],
    enumeration_limit: usize,
) -> Option<Wilcoxon> {
    if differences.is_empty() {
        return None;
    }
    let nonzero: Vec<f64> = differences.iter().copied().filter(|d| *d != 0.0).collect();
    let zeros = differences.len() - nonzero.len();
    let n = nonzero.len();
    let magnitudes: Vec<f64> = nonzero.iter().map(|d| d.abs()).collect();
    let (ranks, ties) = midranks(&magnitudes);
    // `+ 0.0` turns the `-0.0` of an empty float sum into `0`.
    let w_plus: f64 = nonzero
        .iter()
        .zip(&ranks)
        .filter(|(d, _)| **d > 0.0)
        .map(|(_, r)| r)
        .sum::<f64>()
        + 0.0;
    let nf = n as f64;
    let total = nf * (nf + 1.0) / 2.0;
    let w_minus = total - w_plus;
    let mean = nf * (nf + 1.0) / 4.0;
    let variance = nf * (nf + 1.0) * (2.0 * nf + 1.0) / 24.0 - ties / 48.0;
    let z = continuity_z(w_plus, mean, variance);
    let p_normal = if variance > 0.0 { two_sided(z) } else { 1.0 };
    let weights = doubled(&ranks);
    let null = Null::Signs(&weights);
    let (p, method) = if ties > 0.0 || zeros > 0 || n < PERMUTATION_BELOW_N {
        permutation_p(null, (2.0 * w_plus).round() as u64, enumeration_limit)
    } else {
        (p_normal, PMethod::Normal)
    };
    Some(Wilcoxon {
        w_plus,
        w_minus,
        statistic: w_plus.min(w_minus),
        n,
        zeros,
        z,
        p_normal,
        p,
        method,
        min_attainable_p: null.min_attainable_p(),
    })
}

/// `(s - mean - 0.5 sgn(s - mean)) / sqrt(variance)`, the correction stopping at 0; 0 when the
/// variance is 0.
fn continuity_z(statistic: f64, mean: f64, variance: f64) -> f64 {
    if variance <= 0.0 {
        return 0.0;
    }
    let deviation = statistic - mean;
    let corrected = deviation.signum() * (deviation.abs() - 0.5).max(0.0);
    corrected / variance.sqrt()
}

/// Two-sided exact p-value of the signed-rank statistic `w` for `n` untied nonzero differences
/// (ranks `1..=n`; every one of the `2^n` sign patterns counted, `Null::Signs`):
/// `p = min(1, 2 min(P(W+ <= w), P(W+ >= w)))`.
pub fn signed_rank_exact_p(n: usize, w: usize) -> f64 {
    let weights: Vec<u64> = (1..=n as u64).map(|r| 2 * r).collect();
    permutation_p(Null::Signs(&weights), 2 * w as u64, usize::MAX).0
}

/// The result of [`mann_whitney_u`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MannWhitney {
    /// `U1 = R1 - n1(n1+1)/2`: the number of pairs with `x > y`, ties counting half (scipy's
    /// statistic for the first sample).
    pub u1: f64,
    /// `U2 = n1 n2 - U1`.
    pub u2: f64,
    /// Sizes of the two samples.
    pub n1: usize,
    /// Size of the second sample.
    pub n2: usize,
    /// Normal score with tie and continuity corrections (0 when the variance is 0).
    pub z: f64,
    /// Two-sided p-value of the normal approximation.
    pub p_normal: f64,
    /// The p-value reported: the permutation one when there are ties or both samples are smaller
    /// than [`PERMUTATION_BELOW_N`], else the normal one.
    pub p: f64,
    /// How `p` was computed.
    pub method: PMethod,
    /// The smallest two-sided p-value any relabelling of the pooled runs gives.
    pub min_attainable_p: f64,
}

/// Mann–Whitney U test (Wilcoxon rank-sum), two-sided (Mann & Whitney 1947; Hollander & Wolfe
/// §4.1).
///
/// Pool both samples and give midranks; `R1` = sum of the ranks of `x`; `U1 = R1 - n1(n1+1)/2`.
/// Under H0 the pooled runs are exchangeable: every choice of which `n1` of the `N = n1 + n2`
/// pooled runs are `x`'s is equally likely, which with the midranks held fixed is the conditional
/// null distribution of `R1` given the ties; `p = min(1, 2 min(P(U1 <= u), P(U1 >= u)))` from it
/// (`Null::Subsets`, counted completely or estimated, see the module docs; scipy's
/// `permutation_test` of `U1`). That p is reported when there are ties or `n1, n2 <`
/// [`PERMUTATION_BELOW_N`] (R's `wilcox.test` rule; without ties it is the classical exact test).
/// Otherwise the normal approximation: `E[U1] = n1 n2 / 2`, with tie groups `t_g`,
/// `Var[U1] = n1 n2 / 12 * ((N + 1) - sum_g (t_g^3 - t_g) / (N (N - 1)))`,
/// `z = (U1 - E - 0.5 sgn(U1 - E)) / sqrt(Var)`, `p = 2 Q(|z|)` capped at 1 (scipy's
/// `mannwhitneyu(method = "asymptotic", use_continuity = True)`); it is computed always, as
/// `p_normal`. The test is symmetric in its samples.
///
/// Returns `None` when either sample is empty.
pub fn mann_whitney_u(x: &[f64], y: &[f64]) -> Option<MannWhitney> {
    mann_whitney_u_with(x, y, ENUMERATION_LIMIT)
}

/// [`mann_whitney_u`] with the permutation distribution counted completely only up to
/// `enumeration_limit` cell updates (0: always the Monte Carlo estimate).
pub fn mann_whitney_u_with(x: &[f64], y: &[f64], enumeration_limit: usize) -> Option<MannWhitney> {
    if x.is_empty() || y.is_empty() {
        return None;
    }
    let pooled: Vec<f64> = x.iter().chain(y).copied().collect();
    let (ranks, ties) = midranks(&pooled);
    let (n1, n2) = (x.len() as f64, y.len() as f64);
    let r1: f64 = ranks[..x.len()].iter().sum::<f64>() + 0.0;
    let u1 = r1 - n1 * (n1 + 1.0) / 2.0;
    let total = n1 + n2;
    let mean = n1 * n2 / 2.0;
    let variance = if total > 1.0 {
        n1 * n2 / 12.0 * ((total + 1.0) - ties / (total * (total - 1.0)))
    } else {
        0.0
    };
    let z = continuity_z(u1, mean, variance);
    let p_normal = if variance > 0.0 { two_sided(z) } else { 1.0 };
    let weights = doubled(&ranks);
    let null = Null::Subsets(&weights, x.len());
    let small = x.len() < PERMUTATION_BELOW_N && y.len() < PERMUTATION_BELOW_N;
    let (p, method) = if ties > 0.0 || small {
        permutation_p(null, (2.0 * r1).round() as u64, enumeration_limit)
    } else {
        (p_normal, PMethod::Normal)
    };
    Some(MannWhitney {
        u1,
        u2: n1 * n2 - u1,
        n1: x.len(),
        n2: y.len(),
        z,
        p_normal,
        p,
        method,
        min_attainable_p: null.min_attainable_p(),
    })
}

/// Holm's step-down adjusted p-values (Holm 1979, "A simple sequentially rejective multiple test
/// procedure", Scand. J. Statist. 6:65–70), in the input order.
///
/// With `p_(1) <= ... <= p_(m)` sorted ascending (ties kept in input order),
/// `p~_(i) = max_{j <= i} min(1, (m - j + 1) p_(j))`: monotone in the sorted order, capped at 1.
/// Rejecting where `p~ <= alpha` controls the family-wise error rate at `alpha`.
pub fn holm(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&i, &j| p[i].total_cmp(&p[j]).then(i.cmp(&j)));
    let mut adjusted = vec![0.0; m];
    let mut running: f64 = 0.0;
    for (rank, &i) in order.iter().enumerate() {
        let scaled = ((m - rank) as f64 * p[i]).min(1.0);
        running = running.max(scaled);
        adjusted[i] = running;
    }
    adjusted
}

/// The result of [`friedman`].
#[derive(Debug, Clone, PartialEq)]
pub struct Friedman {
    /// Mean rank of each treatment over the blocks (1 = best = lowest value).
    pub mean_ranks: Vec<f64>,
    /// The tie-corrected statistic `Q`.
    pub statistic: f64,
    /// Degrees of freedom `k - 1`.
    pub df: usize,
    /// Upper tail of the chi-square distribution at `Q`.
    pub p: f64,
}

/// Friedman's rank test of `k` treatments over `n` blocks (Friedman 1937; Hollander & Wolfe §7.1;
/// scipy's `friedmanchisquare`): within each block the values get midranks `r_ij`;
/// `R_j = sum_i r_ij`; `Q = (12 / (n k (k+1)) sum_j R_j^2 - 3 n (k+1)) / C` with the tie correction
/// `C = 1 - sum_groups (t^3 - t) / (n (k^3 - k))`; `p = P(chi2_{k-1} >= Q)`. `None` unless every
/// block has the same `k >= 2` values and `n >= 1`; `p = 1` when every block is one tie.
pub fn friedman(blocks: &[Vec<f64>]) -> Option<Friedman> {
    let k = blocks.first()?.len();
    if k < 2 || blocks.iter().any(|b| b.len() != k) {
        return None;
    }
    let n = blocks.len() as f64;
    let kf = k as f64;
    let mut sums = vec![0.0; k];
    let mut ties = 0.0;
    for block in blocks {
        let (ranks, t) = midranks(block);
        ties += t;
        for (s, r) in sums.iter_mut().zip(ranks) {
            *s += r;
        }
    }
    let correction = 1.0 - ties / (n * (kf * kf * kf - kf));
    let raw = 12.0 / (n * kf * (kf + 1.0)) * sums.iter().map(|r| r * r).sum::<f64>()
        - 3.0 * n * (kf + 1.0);
    let (statistic, p) = if correction > 1e-12 {
        let q = (raw / correction).max(0.0);
        (q, chi_square_sf(q, k - 1))
    } else {
        (0.0, 1.0)
    };
    Some(Friedman {
        mean_ranks: sums.iter().map(|s| s / n).collect(),
        statistic,
        df: k - 1,
        p,
    })
}

/// Upper tail `P(chi2_nu >= x)` of the chi-square distribution, in closed form (A&S 26.4.4–5):
/// for even `nu = 2m`, `exp(-x/2) sum_{i<m} (x/2)^i / i!`; for odd `nu = 2m + 1`,
/// `erfc(sqrt(x/2)) + exp(-x/2) sum_{i=1..m} (x/2)^(i - 1/2) / Gamma(i + 1/2)`.
pub fn chi_square_sf(x: f64, nu: usize) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let h = x / 2.0;
    let sum = if nu.is_multiple_of(2) {
        let mut term = 1.0;
        let mut sum = 0.0;
        for i in 0..nu / 2 {
            if i > 0 {
                term *= h / i as f64;
            }
            sum += term;
        }
        (-h).exp() * sum
    } else {
        // term_i = h^(i - 1/2) / Gamma(i + 1/2); term_1 = sqrt(h) / (sqrt(pi) / 2).
        let mut term = h.sqrt() / (0.5 * std::f64::consts::PI.sqrt());
        let mut sum = 0.0;
        for i in 1..=nu / 2 {
            if i > 1 {
                term *= h / (i as f64 - 0.5);
            }
            sum += term;
        }
        erfc(h.sqrt()) + (-h).exp() * sum
    };
    sum.clamp(0.0, 1.0)
}
