//! CMA-ES with IPOP and BIPOP restarts, on pycma's defaults: this file holds the restart
//! strategy, the box transformation and the solver; one descent (the evolution strategy itself:
//! its update, constants and termination) is [`descent`], re-exported.
//!
//! Restarts (pycma's `fmin`, Auger & Hansen 2005 for IPOP, Hansen 2009 "Benchmarking a
//! BI-population CMA-ES on the BBOB-2009 function testbed" for BIPOP), each from a new uniform
//! random mean (pycma restarts from `x0` unless `x0` is a callable; a fixed restart point would
//! waste a multistart): `ipop` doubles `lambda` at every restart; `bipop` alternates a large
//! regime (`lambda_0 2^k` after `k` large runs, `sigma_0`) and a small one (`lambda =
//! floor(lambda_0 (2^k)^(U^2))`, `sigma = sigma_0 0.01^U'`, `maxiter <= budget_large / (2
//! lambda)`), running the small one while its evaluations stay below the large one's (the
//! first run counts as small); `none` stops after one descent ([`StopReason::Converged`]).
//!
//! Bounds: the search runs in the unit cube (`u = (x - l) / (h - l)`, so `sigma0` is a fraction
//! of each range) through pycma's `BoxConstraintsLinQuadTransformation`: the genotype is free,
//! the evaluated phenotype is `T(u)` with `T` the identity on `[0.05, 0.95]`, quadratic down to
//! `-0.05` and up to `1.05` (where `T = 0` and `1`), and periodic (reflected) beyond; the margin
//! `0.05` is pycma's `min(range / 2, max(1, |bound|) / 20)` for the bounds 0 and 1.
//!
//! Why not the `cmaes` crate (0.2.2): it depends on rand 0.8 and nalgebra 0.33 (a second copy
//! of each beside ours), cannot draw from our `ChaCha8Rng` 0.9, evaluates whole generations and
//! so overruns a budget, and has no bounds; what is needed here is one descent's update (above)
//! plus the restart logic, on nalgebra 0.34.

mod descent;

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;

use super::{Evaluator, Solver, SolverOutput, StopReason};
pub use descent::{Descent, Termination};

/// The restart strategy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Restarts {
    /// Alternating large (doubling) and small populations (Hansen 2009).
    #[default]
    Bipop,
    /// The population doubles at every restart (Auger & Hansen 2005).
    Ipop,
    /// One descent only.
    None,
}

/// Settings of [`Cmaes`].
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CmaesSettings {
    /// The restart strategy.
    pub restarts: Restarts,
    /// `lambda` of the first descent, at least 2; default `4 + floor(3 ln n)`.
    pub population: Option<usize>,
    /// The initial step size as a fraction of each variable's range, in (0, 1]; default 0.3.
    pub sigma0: f64,
}

impl Default for CmaesSettings {
    fn default() -> Self {
        CmaesSettings {
            restarts: Restarts::Bipop,
            population: None,
            sigma0: 0.3,
        }
    }
}

impl CmaesSettings {
    /// Checks every setting's range; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        if let Some(lambda) = self.population
            && lambda < 2
        {
            return Err(format!("population: {lambda} must be at least 2"));
        }
        if !(self.sigma0 > 0.0 && self.sigma0 <= 1.0) {
            return Err(format!("sigma0: {} must lie in (0, 1]", self.sigma0));
        }
        Ok(())
    }

    /// `lambda` of the first descent in `n` dimensions.
    pub fn first_population(&self, n: usize) -> usize {
        self.population.unwrap_or_else(|| default_population(n))
    }
}

/// `4 + floor(3 ln n)` (tutorial, Table 1).
pub fn default_population(n: usize) -> usize {
    4 + (3.0 * (n as f64).ln()).floor() as usize
}

/// pycma's `BoxConstraintsLinQuadTransformation` for the bounds `[0, 1]` (margins `0.05`): the
/// identity on `[0.05, 0.95]`, quadratic to `0` at `-0.05` and to `1` at `1.05`, periodic with
/// period `2.2` (reflected) beyond.
pub fn box_transform(y: f64) -> f64 {
    const LB: f64 = 0.0;
    const UB: f64 = 1.0;
    const AL: f64 = 0.05;
    const AU: f64 = 0.05;
    let mut y = y;
    let invertible = LB - 2.0 * AL - (UB - LB) / 2.0..=UB + 2.0 * AU + (UB - LB) / 2.0;
    if !invertible.contains(&y) {
        let r = 2.0 * (UB - LB + AL + AU);
        let s = LB - 2.0 * AL - (UB - LB) / 2.0;
        y -= r * ((y - s) / r).floor();
    }
    if y > UB + AU {
        y -= 2.0 * (y - UB - AU);
    }
    if y < LB - AL {
        y += 2.0 * (LB - AL - y);
    }
    if y < LB + AL {
        y = LB + (y - (LB - AL)).powi(2) / 4.0 / AL;
    }
    if y > UB - AU {
        y = UB - (y - (UB + AU)).powi(2) / 4.0 / AU;
    }
    y
}

/// The inverse of [`box_transform`] on `[0, 1]`: the genotype in `[-0.05, 1.05]` of a point of
/// the box (pycma maps its `x0` to the genotype the same way).
pub fn box_transform_inverse(y: f64) -> f64 {
    const AL: f64 = 0.05;
    const AU: f64 = 0.05;
    let y = y.clamp(0.0, 1.0);
    if y < AL {
        -AL + 2.0 * (AL * y).sqrt()
    } else if y > 1.0 - AU {
        1.0 + AU - 2.0 * (AU * (1.0 - y)).sqrt()
    } else {
        y
    }
}

/// CMA-ES with restarts in the bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct Cmaes {
    /// Its settings.
    pub settings: CmaesSettings,
}

impl Solver for Cmaes {
    /// The first descent starts from `starts[0]` (clamped into the box, mapped to its genotype by
    /// [`box_transform_inverse`]) when given; every other
    /// descent from a uniform random point. Every evaluation goes through the [`Evaluator`],
    /// checked first, so a run stops on exactly its budget, mid-generation if need be.
    /// Candidates: the evaluator's best, then the best point of each descent, best first.
    fn solve(
        &self,
        evaluator: &mut Evaluator<'_>,
        rng: &mut ChaCha8Rng,
        starts: &[Vec<f64>],
    ) -> SolverOutput {
        let s = &self.settings;
        let problem = evaluator.problem();
        let (lower, upper) = (problem.lower().to_vec(), problem.upper().to_vec());
        let n = lower.len();
        // The phenotype of a genotype, written into `x`.
        let to_box = |u: &[f64], x: &mut [f64]| {
            for ((x, &u), (&lo, &hi)) in x.iter_mut().zip(u).zip(lower.iter().zip(&upper)) {
                *x = (lo + box_transform(u) * (hi - lo)).clamp(lo, hi);
            }
        };
        let mut x = vec![0.0; n];
        let mut values = Vec::new();
        let lambda0 = s.first_population(n);
        let mut pool: Vec<(f64, Vec<f64>)> = Vec::new();
        let (mut small_evaluations, mut large_evaluations) = (0u64, 0u64);
        let (mut run, mut small_runs) = (0u32, 0u32);
        let mut stop = StopReason::Budget;
        'restarts: while !evaluator.exhausted() {
            let mean: Vec<f64> = match (run, starts.first()) {
                (0, Some(start)) => problem
                    .clamp(start)
                    .iter()
                    .zip(lower.iter().zip(&upper))
                    .map(|(&x, (&lo, &hi))| box_transform_inverse((x - lo) / (hi - lo)))
                    .collect(),
                _ => (0..n).map(|_| rng.random::<f64>()).collect(),
            };
            let large_exponent = run.saturating_sub(small_runs) as i32;
            let (lambda, sigma, small, cap) = match s.restarts {
                Restarts::None if run > 0 => {
                    stop = StopReason::Converged;
                    break;
                }
                Restarts::None => (lambda0, s.sigma0, true, None),
                Restarts::Ipop => (lambda0 << run.min(30), s.sigma0, false, None),
                Restarts::Bipop if run == 0 => (lambda0, s.sigma0, true, None),
                Restarts::Bipop if small_evaluations < large_evaluations.max(1) => {
                    small_runs += 1;
                    let exponent = run.saturating_sub(small_runs) as i32;
                    let u: f64 = rng.random();
                    let u2: f64 = rng.random();
                    let multiplier = 2f64.powi(exponent);
                    let lambda = ((lambda0 as f64 * multiplier.powf(u2 * u2)) as usize).max(2);
                    let sigma = s.sigma0 * 0.01f64.powf(u);
                    let cap = 0.5 * large_evaluations as f64 / lambda as f64;
                    (lambda, sigma, true, Some(cap))
                }
                Restarts::Bipop => (lambda0 << large_exponent.min(30), s.sigma0, false, None),
            };
            let mut descent = Descent::new(&mean, sigma, lambda);
            if let Some(cap) = cap {
                descent.limit_generations(cap);
            }
            let used_before = evaluator.used();
            let mut best: Option<(f64, Vec<f64>)> = None;
            loop {
                let points = descent.ask(rng);
                values.clear();
                for u in points.column_iter() {
                    if evaluator.exhausted() {
                        break;
                    }
                    to_box(u.as_slice(), &mut x);
                    let value = evaluator.value(&x);
                    if best.as_ref().is_none_or(|(b, _)| value < *b) {
                        best = Some((value, x.clone()));
                    }
                    values.push(value);
                }
                if values.len() < points.ncols() {
                    pool.extend(best);
                    break 'restarts;
                }
                descent.tell(&values);
                if descent.stop().is_some() {
                    break;
                }
            }
            pool.extend(best);
            let used = evaluator.used() - used_before;
            if small {
                small_evaluations += used;
            } else {
                large_evaluations += used;
            }
            run += 1;
        }
        let candidates =
            super::argmin_glue::distinct_candidates(evaluator.best().map(|(_, z)| z), pool);
        SolverOutput { stop, candidates }
    }
}
