//! How a design holds when it is built (docs/tolerance.md): its built dimensions, each link and angle on its
//! own, within a tolerance box, with the alignment shop's toe adjustment.
//!
//! # The built linkage
//!
//! A design fixes the nominal built dimensions `p0` of its mechanism
//! ([`Mechanism::built_dimensions`]): for the six-bar `a_L, a_R, b_L, b_R, c_L, c_R, d, B_x, B_y,
//! beta_L, beta_R`, every pair equal. A built linkage is any `p` in the box
//! `|p_j - p0_j| <= tol_j` (`tol_j` the length tolerance in cm for a length or a pivot coordinate,
//! the angle tolerance in degrees for an arm angle); its position chain is the mechanism's with
//! each link's own length ([`Linkage`] holds them), so at `p = p0` it is exactly the design's.
//!
//! # The toe adjustment
//!
//! `adjust = "toe"`: after the errors are drawn, the right tie rod (the four-bar's one tie rod) is
//! re-set so that `delta_o = 0` at `delta_i = 0`, as an alignment shop does. In closed form: the
//! right arm must point at `theta = beta_R` (eq. 10 with `delta_o = 0`), so its end is
//! `C2* = A2 + a_R (cos beta_R, sin beta_R)`, and the tie rod's length is the distance from its
//! other end at `delta_i = 0` (`D2`, `R2`, or the four-bar's `C1`, none of which depends on it) to
//! `C2*`. The triangle of that tie rod then closes at `C2*` on its configured side, or at the
//! mirror image of `C2*` when the built linkage cannot be aligned on that branch (reported as
//! such: its straight-ahead error stays).
//!
//! # The numbers
//!
//! `M(p)`: the largest `|eps|` (eq. 31) of the built, adjusted linkage over the dense sweep of the
//! turning directions the objective includes (as the metrics measure it).
//! - `tol_worst_err_deg`: the largest `M` found over the box — every vertex (`2^n`, `n <= 11`),
//!   then a compass search inside the box from the worst few, and never less than any Monte Carlo
//!   sample (a sample that beats the search is the answer, and the search is reported beaten). A
//!   real built linkage reaches it: a lower bound on the true worst case, never an estimate.
//! - `tol_bound_err_deg`: the first-order estimate `max_k (|eps_k| + sum_j |d eps_k/dp_j| tol_j)`
//!   over the near-active extrema `k` (within a relative 1e-3 of `M(p0)`): at a design with tied
//!   extrema (any symmetric linkage with both turns) `M` has a kink, and each extremum's own
//!   gradient is what bounds it.
//! - `tol_p50_err_deg`, `tol_p95_err_deg`, `tol_ok_fraction`: seeded Monte Carlo, each dimension
//!   uniform in its interval.
//! - `sensitivity_<dimension>` `= d|eps_k|/dp_j` at `p0` after the adjustment of the extremum `k`
//!   that gives the bound, deg per cm (per deg for an angle). Each sweep point's error is
//!   differentiated exactly at its fixed sweep parameter ([`FirstOrder::exact`], `exact.rs`): the
//!   tangent chain of the built linkage, the toe re-set `L = |C2* - D2(0)|` differentiated
//!   implicitly (`dL = (C2* - D2)^T (dC2* - dD2) / L`), its effect on `delta_o` added by the chain
//!   rule. [`FirstOrder::of`] keeps the central differences of step [`SENSITIVITY_STEP`] (the
//!   robust refinement's model, and the tests' check of the exact one).
//!
//! # The cost
//!
//! Every built linkage is one dense sweep (`sweep.rs`: the metrics' sweep, bit for bit, with the
//! objective's angles and Ackermann angles computed once, no allocation per point, and only what
//! `M` and the status read; the right turn only with `turns = "both"`). The vertices, the climbs
//! from the worst four and the Monte Carlo samples are evaluated in parallel when rayon has
//! threads; the samples are drawn in order from the one seeded generator before they are
//! evaluated, and every reduction (the sort of the vertices, the best climb, the worst sample)
//! runs in a fixed order, so a report is the same bits on any number of threads.
//!
//! The model knows nothing of budgets: this runs after a run's budget, and its cost is the
//! caller's to report.

mod exact;
mod sweep;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

pub use sweep::{SweepOutcome, Sweeper};

use super::design::Design;
use super::mechanism::{Linkage, Mechanism};
use super::metrics::{self, Status};
use super::objective::{Objective, Turns};

/// Central-difference step of the sensitivities (cm, or degrees for an angle).
pub const SENSITIVITY_STEP: f64 = 1e-4;

/// Monte Carlo samples by default.
pub const DEFAULT_SAMPLES: usize = 1000;

/// Vertices of the box searched from (the worst few).
const CLIMB_STARTS: usize = 4;

/// Compass-search step halvings in the climb.
const CLIMB_HALVINGS: usize = 12;

/// What is done after the errors are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Adjust {
    /// The right tie rod re-set so that the wheels point straight ahead together (the default).
    #[default]
    Toe,
    /// Nothing.
    None,
}

/// A tolerance box: every length (pivot coordinates, rack length and height included) within
/// `length` cm, every arm angle within `angle` degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Length tolerance (cm).
    pub length: f64,
    /// Angle tolerance (degrees).
    pub angle: f64,
    /// The adjustment after manufacture.
    pub adjust: Adjust,
    /// Monte Carlo samples.
    pub samples: usize,
}

impl Tolerance {
    /// A box of `length` cm and `angle` degrees, with the toe adjustment and the default samples.
    pub fn new(length: f64, angle: f64) -> Tolerance {
        Tolerance {
            length,
            angle,
            adjust: Adjust::Toe,
            samples: DEFAULT_SAMPLES,
        }
    }

    /// This box's half-widths with the adjustment and samples of `table` (a manifest's
    /// `[tolerance]`, so that the analysis repeats that manifest's runs), or as it is without one.
    pub fn with_settings_of(self, table: Option<Tolerance>) -> Tolerance {
        match table {
            Some(table) => Tolerance {
                length: self.length,
                angle: self.angle,
                ..table
            },
            None => self,
        }
    }

    /// The half-width of the box in each built dimension of `mechanism`.
    pub fn widths(&self, mechanism: Mechanism) -> Vec<f64> {
        mechanism
            .built_dimensions()
            .iter()
            .map(|name| {
                if is_angle(name) {
                    self.angle
                } else {
                    self.length
                }
            })
            .collect()
    }
}

/// True for an arm-angle dimension (`beta_L`, `beta_R`).
pub fn is_angle(name: &str) -> bool {
    name.starts_with("beta")
}

/// The nominal built dimensions of a design (docs/model.md#built-dimensions), in [`Mechanism::built_dimensions`] order.
pub fn nominal(objective: &Objective, x: &Design) -> Vec<f64> {
    let l = objective.linkage(x);
    let beta = x[super::design::BETA];
    let mut values = l.mechanism.model().built_values(&l);
    values.extend([beta, beta]);
    values
}

/// The built linkage of dimensions `p` (in [`Mechanism::built_dimensions`] order: the
/// mechanism's own, then the arm angles `beta_L`, `beta_R`), adjusted as `adjust` says.
pub fn built(objective: &Objective, p: &[f64], adjust: Adjust) -> Linkage {
    let mut l = Linkage::new(
        objective.vehicle(),
        &[0.0; super::N_VARS],
        objective.configuration(),
    );
    let (lengths, angles) = p.split_at(p.len() - 2);
    l.mechanism.model().build(&mut l, lengths);
    (l.sin_beta_left, l.cos_beta_left) = angles[0].to_radians().sin_cos();
    (l.sin_beta_right, l.cos_beta_right) = angles[1].to_radians().sin_cos();
    if adjust == Adjust::Toe {
        l.align_toe();
    }
    l
}

/// `M` of a built linkage (module docs) and whether it stays `ok` (its status by the metrics'
/// rules).
pub fn error_of(objective: &Objective, linkage: &Linkage) -> (f64, bool) {
    let (errors, ok) = errors_and_status(objective, linkage);
    (errors.iter().map(|e| e.abs()).fold(0.0_f64, f64::max), ok)
}

/// Extrema within this relative band of the maximum count as active for the bound.
const ACTIVE_BAND: f64 = 1e-3;

/// The signed errors (eq. 31) of a built linkage at the dense sweep's points, left turns then
/// (with `turns = "both"`) right turns, each at its fixed sweep parameter; and whether it is `ok`.
fn errors_and_status(objective: &Objective, linkage: &Linkage) -> (Vec<f64>, bool) {
    let sweep = metrics::sweep_linkage(objective, linkage, objective.settings().sweep_points);
    let right: &[metrics::SweepPoint] = match objective.settings().turns {
        Turns::Left => &[],
        Turns::Both => &sweep.right,
    };
    let errors = sweep
        .left
        .iter()
        .chain(right)
        .map(|p| p.error_deg)
        .collect();
    (
        errors,
        metrics::sweep_status(objective, &sweep) == Status::Ok,
    )
}

/// [`errors_and_status`]' errors alone (the left turns' sweep alone when the objective has no
/// right turns: the status, which needs the right turn, is not asked for).
fn sweep_errors(objective: &Objective, linkage: &Linkage) -> Vec<f64> {
    match objective.settings().turns {
        Turns::Left => {
            metrics::left_sweep_linkage(objective, linkage, objective.settings().sweep_points)
                .iter()
                .map(|p| p.error_deg)
                .collect()
        }
        Turns::Both => errors_and_status(objective, linkage).0,
    }
}

/// The first-order model of the built linkage's errors around its nominal dimensions `p0`: the
/// signed errors `eps_k` (eq. 31) of the adjusted nominal built linkage at the dense sweep's
/// points, left turns then right, and their gradients `d eps_k / d p_j` at each point's fixed
/// sweep parameter: exact ([`FirstOrder::exact`]) or by central differences of step
/// [`SENSITIVITY_STEP`] ([`FirstOrder::of`]).
#[derive(Debug, Clone, PartialEq)]
pub struct FirstOrder {
    /// The nominal built dimensions `p0`.
    pub nominal: Vec<f64>,
    /// `eps_k` at `p0` (degrees).
    pub errors: Vec<f64>,
    /// `d eps_k / d p_j`, one column (over `k`) per built dimension `j`.
    pub gradients: Vec<Vec<f64>>,
    /// How many of the points are left turns (the rest are right turns).
    pub left: usize,
}

impl FirstOrder {
    /// The model of design `x` by central differences: `1 + 2n` built linkages, `n` its built
    /// dimensions (the robust refinement's).
    pub fn of(objective: &Objective, x: &Design, adjust: Adjust) -> FirstOrder {
        let p0 = nominal(objective, x);
        let errors = sweep_errors(objective, &built(objective, &p0, adjust));
        let gradients = (0..p0.len())
            .map(|j| {
                let (mut plus, mut minus) = (p0.clone(), p0.clone());
                plus[j] += SENSITIVITY_STEP;
                minus[j] -= SENSITIVITY_STEP;
                let up = sweep_errors(objective, &built(objective, &plus, adjust));
                let down = sweep_errors(objective, &built(objective, &minus, adjust));
                up.iter()
                    .zip(&down)
                    .map(|(u, d)| (u - d) / (2.0 * SENSITIVITY_STEP))
                    .collect()
            })
            .collect();
        FirstOrder {
            nominal: p0,
            left: objective.settings().sweep_points.max(2).min(errors.len()),
            errors,
            gradients,
        }
    }

    /// Built linkages a model by central differences ([`FirstOrder::of`]) costs for a mechanism
    /// with `n` built dimensions.
    pub fn linkages(n: usize) -> usize {
        1 + 2 * n
    }

    /// `d eps_k / d p_j` of point `k` (NaN where a perturbed sweep has fewer points).
    pub fn gradient(&self, k: usize) -> Vec<f64> {
        self.gradients
            .iter()
            .map(|c| c.get(k).copied().unwrap_or(f64::NAN))
            .collect()
    }

    /// The first-order worst case of point `k` over the box of half-widths `widths`:
    /// `|eps_k| + sum_j |d eps_k / d p_j| w_j` (docs/tolerance.md#the-robust-refinement).
    pub fn worst(&self, k: usize, widths: &[f64]) -> f64 {
        self.errors[k].abs()
            + self
                .gradients
                .iter()
                .zip(widths)
                .map(|(c, w)| c.get(k).map_or(f64::NAN, |g| g.abs() * w))
                .sum::<f64>()
    }
}

/// What the tolerance analysis of one design found (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct ToleranceReport {
    /// The names of the built dimensions.
    pub dimensions: Vec<&'static str>,
    /// `M` at the nominal built linkage, adjusted (degrees).
    pub nominal_err_deg: f64,
    /// The largest `M` found over the box (degrees).
    pub worst_err_deg: f64,
    /// The built dimensions that reach it.
    pub worst_point: Vec<f64>,
    /// True when a Monte Carlo sample beat the vertex search and the climb.
    pub search_beaten: bool,
    /// `M(p0) + sum_j |dM/dp_j| tol_j` (degrees).
    pub bound_err_deg: f64,
    /// Median `M` of the samples (degrees).
    pub p50_err_deg: f64,
    /// 95th percentile of `M` over the samples (degrees).
    pub p95_err_deg: f64,
    /// Fraction of the samples that stay `ok`.
    pub ok_fraction: f64,
    /// `dM/dp_j` (degrees per cm, per degree for an angle).
    pub sensitivities: Vec<f64>,
    /// Built linkages evaluated.
    pub evaluations: usize,
}

impl ToleranceReport {
    /// The columns `evaluate --tolerance` prints and a run records (docs/tolerance.md), in
    /// order, as text (`ms` the analysis's wall time): the numbers, `tol_search_beaten`
    /// `true`/`false`, then `sensitivity_<dimension>` and `tol_worst_<dimension>` for the
    /// mechanism's own dimensions.
    pub fn columns(&self, ms: f64) -> Vec<(String, String)> {
        let mut columns: Vec<(String, String)> = [
            ("tol_nominal_err_deg", self.nominal_err_deg.to_string()),
            ("tol_worst_err_deg", self.worst_err_deg.to_string()),
            ("tol_search_beaten", self.search_beaten.to_string()),
            ("tol_bound_err_deg", self.bound_err_deg.to_string()),
            ("tol_p50_err_deg", self.p50_err_deg.to_string()),
            ("tol_p95_err_deg", self.p95_err_deg.to_string()),
            ("tol_ok_fraction", self.ok_fraction.to_string()),
        ]
        .map(|(name, value)| (name.to_string(), value))
        .to_vec();
        for (name, value) in self.dimensions.iter().zip(&self.sensitivities) {
            columns.push((format!("sensitivity_{name}"), value.to_string()));
        }
        for (name, value) in self.dimensions.iter().zip(&self.worst_point) {
            columns.push((format!("tol_worst_{name}"), value.to_string()));
        }
        columns.push(("tol_evaluations".into(), self.evaluations.to_string()));
        columns.push(("tol_ms".into(), format!("{ms:.1}")));
        columns
    }
}

/// The tolerance analysis of design `x` (module docs), its Monte Carlo seeded by `seed`.
pub fn analyse(
    objective: &Objective,
    x: &Design,
    tolerance: &Tolerance,
    seed: u64,
) -> ToleranceReport {
    let widths = tolerance.widths(objective.mechanism());
    analyse_box(objective, x, &widths, tolerance, seed)
}

/// [`analyse`] over a box of the given half-widths per built dimension (0 holds a dimension at
/// its nominal value); `tolerance` gives the adjustment and the samples.
pub fn analyse_box(
    objective: &Objective,
    x: &Design,
    widths: &[f64],
    tolerance: &Tolerance,
    seed: u64,
) -> ToleranceReport {
    let mechanism = objective.mechanism();
    // The bound and the sensitivities from the near-active extrema of the first-order model.
    let model = FirstOrder::exact(objective, x, tolerance.adjust);
    let p0 = model.nominal.clone();
    let widths = widths.to_vec();
    let n = p0.len();
    let errors0 = &model.errors;
    let nominal_err_deg = errors0.iter().map(|e| e.abs()).fold(0.0_f64, f64::max);
    let active: Vec<usize> = (0..errors0.len())
        .filter(|&k| errors0[k].abs() >= (1.0 - ACTIVE_BAND) * nominal_err_deg)
        .collect();
    let steepest = active
        .iter()
        .copied()
        .max_by(|&a, &b| model.worst(a, &widths).total_cmp(&model.worst(b, &widths)));
    let (bound_err_deg, sensitivities) = match steepest {
        // `d|eps_k|/dp_j` of the extremum: its error's gradient, signed by its error.
        Some(k) => (
            model.worst(k, &widths),
            model
                .gradient(k)
                .iter()
                .map(|g| errors0[k].signum() * g)
                .collect(),
        ),
        None => (nominal_err_deg, vec![0.0; n]),
    };
    // `M` (and the status) of the built linkage of dimensions `p`, on a sweep made once.
    let sweeper = Sweeper::new(objective);
    let m = |p: &[f64], status: bool| {
        let outcome = sweeper.sweep(&built(objective, p, tolerance.adjust), status);
        (outcome.max_abs_deg, outcome.ok)
    };
    // The model's one built linkage.
    let mut evaluations = 1;

    // Every vertex of the box (of the dimensions it does not hold), in parallel; the worst
    // first, ties in the order of the vertices.
    let free: Vec<usize> = (0..n).filter(|&j| widths[j] > 0.0).collect();
    let vertex = |bits: usize| -> Vec<f64> {
        let mut p = p0.clone();
        for (k, &j) in free.iter().enumerate() {
            p[j] += if bits >> k & 1 == 1 {
                widths[j]
            } else {
                -widths[j]
            };
        }
        p
    };
    let vertex_errors: Vec<f64> = (0..1usize << free.len())
        .into_par_iter()
        .map(|bits| m(&vertex(bits), false).0)
        .collect();
    evaluations += vertex_errors.len();
    let mut order: Vec<usize> = (0..vertex_errors.len()).collect();
    order.sort_by(|&a, &b| vertex_errors[b].total_cmp(&vertex_errors[a]));
    let (mut worst_err_deg, mut worst_point) = (vertex_errors[order[0]], vertex(order[0]));

    // A compass search inside the box from the worst few vertices, each on its own (in
    // parallel): each dimension stepped up and down (clamped to the box), the step halved when no
    // move gains. The climbs are taken in the order of their vertices.
    let climbs: Vec<(f64, Vec<f64>, usize)> = order
        .iter()
        .take(CLIMB_STARTS)
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(|&start| {
            let (mut err, mut p) = (vertex_errors[start], vertex(start));
            let mut count = 0;
            let mut step: Vec<f64> = widths.iter().map(|w| 0.5 * w).collect();
            for _ in 0..CLIMB_HALVINGS {
                let mut moved = true;
                while moved {
                    moved = false;
                    for &j in &free {
                        for sign in [1.0, -1.0] {
                            let here = p[j];
                            let there =
                                (here + sign * step[j]).clamp(p0[j] - widths[j], p0[j] + widths[j]);
                            if there == here {
                                continue;
                            }
                            p[j] = there;
                            count += 1;
                            let (e, _) = m(&p, false);
                            if e > err {
                                err = e;
                                moved = true;
                            } else {
                                p[j] = here;
                            }
                        }
                    }
                }
                step.iter_mut().for_each(|s| *s *= 0.5);
            }
            (err, p, count)
        })
        .collect();
    for (err, p, count) in climbs {
        evaluations += count;
        if err > worst_err_deg {
            (worst_err_deg, worst_point) = (err, p);
        }
    }

    // Monte Carlo, each dimension uniform in its interval: the samples drawn in order from the
    // one seeded generator, evaluated in parallel, taken in order.
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let draws: Vec<f64> = (0..tolerance.samples * n)
        .map(|i| p0[i % n] + widths[i % n] * rng.random_range(-1.0..=1.0))
        .collect();
    let outcomes: Vec<(f64, bool)> = draws.par_chunks(n.max(1)).map(|p| m(p, true)).collect();
    evaluations += outcomes.len();
    let mut errors = Vec::with_capacity(tolerance.samples);
    let mut ok = 0usize;
    let mut search_beaten = false;
    for (i, &(e, is_ok)) in outcomes.iter().enumerate() {
        ok += usize::from(is_ok);
        if e > worst_err_deg {
            (worst_err_deg, worst_point) = (e, draws[i * n..(i + 1) * n].to_vec());
            search_beaten = true;
        }
        errors.push(e);
    }
    errors.sort_by(f64::total_cmp);
    let quantile = |q: f64| -> f64 {
        if errors.is_empty() {
            return f64::NAN;
        }
        // The type-7 quantile (R's default): linear between order statistics.
        let h = q * (errors.len() - 1) as f64;
        let (lo, frac) = (h.floor() as usize, h.fract());
        let hi = (lo + 1).min(errors.len() - 1);
        errors[lo] + frac * (errors[hi] - errors[lo])
    };
    ToleranceReport {
        dimensions: mechanism.built_dimensions().to_vec(),
        nominal_err_deg,
        worst_err_deg,
        worst_point,
        search_beaten,
        bound_err_deg,
        p50_err_deg: quantile(0.5),
        p95_err_deg: quantile(0.95),
        ok_fraction: if tolerance.samples == 0 {
            f64::NAN
        } else {
            ok as f64 / tolerance.samples as f64
        },
        sensitivities,
        evaluations,
    }
}
