//! The minimax bounder: the largest structural error over the continuum of steering angles
//! (eq. 31; docs/certify.md#minimax).
//!
//! # The problem
//!
//! With `d_max = delta_i,max`, `iota(lambda; x) = -delta_o(lambda; x)` the right wheel's inner
//! angle when the left wheel stands at `lambda < 0`, and `Lambda_A = -delta_oA(d_max)` the
//! left-wheel angle of the last right-turn precision point:
//!
//! ```text
//! E_L(x) = sup_{d in [0, d_max]} |delta_oA(d) - delta_o(d; x)|
//! E_R(x) = sup { |delta_oA(iota(lambda; x)) + lambda| : lambda in [-90, 0], iota(lambda; x) in [0, d_max] }
//! M(x)   = E_L(x)  (turns = "left"),  max(E_L, E_R)  (turns = "both")
//! ```
//!
//! minimized over the designs that assemble and meet the floor (`g_j <= 0`, `|cos mu_j| <= cos
//! mu_min`) at every `delta_i` of `[Lambda, d_max]`, `Lambda = 0` with left turns only and,
//! with both, the least of `Lambda_A` and the least `lambda` with `iota` in `[0, d_max]`. This
//! is the metrics' minimax of docs/objective.md with the 401-point sweep replaced by its limit.
//!
//! # The bounds
//!
//! *Lower*, over a box `X`, from finite sets of left-turn angles `S_L` in `[0, d_max]` and
//! right-turn left-wheel angles `S_R` in `[Lambda_A, 0)`: `X` is infeasible if at any angle of
//! `S_L`, `S_R` or the objective's precision points an assembly row or floor term is certainly
//! positive (these angles lie in `[Lambda_A, d_max]`, where every feasible design must close);
//! otherwise
//!
//! ```text
//! lb(X) = max( max_{d in S_L} mig eps(X, d),  max_{lambda in S_R, iota(X, lambda) in [0, d_max]} mig (delta_oA(iota(X, lambda)) + lambda) )
//! ```
//!
//! (`mig` the least magnitude of an interval). The sets grow: whenever the incumbent changes,
//! the local maxima of its error (found on the dense sweep and polished in `f64`) join them, so
//! the bound at the minimizer tends to `M` there. A bound computed with fewer angles is still a
//! bound, and [`super::certificate::check`] re-proves every leaf with the final sets.
//!
//! *Upper*, at a point `x^`: `E_L` and `E_R` are enclosed by a one-dimensional branch and bound
//! over angle intervals (the error's enclosure over each; the intervals on which `iota` is
//! certainly outside `[0, d_max]` dropped), to `1e-6` degrees; and the constraints are proved
//! over `[Lambda, d_max]` by bisection of angle intervals: every assembly row `<= 0`, every floor
//! term `<= FLOOR_TOLERANCE` (a floor that is active at the optimum can only be proved to a
//! tolerance: the incumbent is feasible to within it, about 1e-4 degrees of transmission
//! angle).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::{Bound, Bounder, Incumbent, LeastSquares, Setup};
use crate::model::interval::Interval;
use crate::model::interval_chain::DesignBox;
use crate::model::sweep_error::{self, Turn};
use crate::model::{Design, Turns};
use crate::solve::sqp::{Sqp, SqpObjective, SqpSettings};
use crate::solve::{Evaluator, Solver};

/// The minimax target: absolute gap in degrees.
pub const MINIMAX_GAP_DEG: f64 = 1e-4;

/// The tolerance to which the incumbent's floor terms `|cos mu| - cos mu_min` are proved `<= 0`.
pub const FLOOR_TOLERANCE: f64 = 1e-6;

/// The resolution of the incumbent's enclosure of `M` (degrees).
const CONTINUUM_RESOLUTION_DEG: f64 = 1e-6;

/// The sample angles of the lower bound (degrees).
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Samples {
    /// Left-turn angles `S_L` in `[0, d_max]`.
    pub left: Vec<f64>,
    /// Right-turn left-wheel angles `S_R` in `[Lambda_A, 0)`.
    pub right: Vec<f64>,
}

/// The least magnitude of an interval.
pub fn mig(x: Interval) -> f64 {
    if x.lo > 0.0 {
        x.lo
    } else if x.hi < 0.0 {
        -x.hi
    } else {
        0.0
    }
}

fn mag(x: Interval) -> f64 {
    x.lo.abs().max(x.hi.abs())
}

/// The minimax bounder (module docs).
pub struct Minimax<'a> {
    setup: &'a Setup,
    /// The sample angles, grown as the incumbent improves.
    pub samples: Samples,
    local_runs: usize,
}

impl<'a> Minimax<'a> {
    /// The bounder of a setup with the initial samples: 41 left-turn angles, 20 right-turn ones.
    pub fn new(setup: &'a Setup) -> Minimax<'a> {
        let d_max = setup.objective.vehicle().max_inner_deg;
        let left = (0..=40).map(|j| d_max * j as f64 / 40.0).collect();
        let right = if both(setup) {
            let end = lambda_a(setup);
            (1..=20).map(|j| end * j as f64 / 20.0).collect()
        } else {
            Vec::new()
        };
        Minimax {
            setup,
            samples: Samples { left, right },
            local_runs: 0,
        }
    }

    /// The lower bound over a box with given samples (module docs).
    pub fn lower(setup: &Setup, samples: &Samples, x: &DesignBox) -> Bound {
        let model = &setup.model;
        let d_max = setup.objective.vehicle().max_inner_deg;
        let infeasible = |at: &crate::model::interval_chain::AtAngle| {
            at.rows.iter().any(|g| g.lo > 0.0) || at.floor.iter().any(|q| q.lo > 0.0)
        };
        for &d in setup.objective.precision_deg() {
            if infeasible(&model.at(x, Interval::point(d))) {
                return Bound::Infeasible;
            }
        }
        let mut lower: f64 = 0.0;
        for &d in &samples.left {
            let delta = Interval::point(d);
            let at = model.at(x, delta);
            if infeasible(&at) {
                return Bound::Infeasible;
            }
            lower = lower.max(mig(model.error_of(delta, at.outer_deg)));
        }
        for &l in &samples.right {
            let at = model.at(x, Interval::point(l));
            if infeasible(&at) {
                return Bound::Infeasible;
            }
            let iota = -at.outer_deg;
            if iota.lo >= 0.0 && iota.hi <= d_max {
                lower = lower.max(mig(model.ackermann_deg(iota) + Interval::point(l)));
            }
        }
        Bound::Lower(lower)
    }

    /// The incumbent of a design: `M` enclosed over the continuum and the constraints proved
    /// (module docs), with the local maxima of its error; `None` when feasibility is not proved.
    pub fn incumbent_at(setup: &Setup, design: &Design) -> Option<(Incumbent, Samples)> {
        let point = design.map(Interval::point);
        let d_max = setup.objective.vehicle().max_inner_deg;
        let model = &setup.model;
        let left = continuum_max(0.0, d_max, |d| {
            let at = model.at(&point, d);
            Some(model.error_of(d, at.outer_deg))
        });
        let (mut value, mut from) = (left.0, 0.0);
        if both(setup) {
            let right = continuum_max(-90.0, 0.0, |l| {
                let iota = (-model.at(&point, l).outer_deg).intersect(Interval::new(0.0, d_max));
                (!iota.is_empty()).then(|| model.ackermann_deg(iota) + l)
            });
            value = Interval::new(value.lo.max(right.0.lo), value.hi.max(right.0.hi));
            from = lambda_a(setup).min(right.1);
        }
        if !feasible(setup, &point, from, d_max) {
            return None;
        }
        let sweep = sweep_error::dense_sweep(&setup.objective, design);
        let samples = local_maxima(setup, &point, &sweep);
        Some((
            Incumbent {
                design: *design,
                value,
                f64_value: sweep.max_abs_deg,
            },
            samples,
        ))
    }

    /// The crate's minimax solver (least squares, then the exchange of `src/solve/sqp`) from a
    /// point of the free variables: its best design.
    pub fn local_run(setup: &Setup, start: &[f64], budget: u64) -> Design {
        let sqp = Sqp {
            settings: SqpSettings {
                objective: SqpObjective::Minimax,
                ..SqpSettings::default()
            },
        };
        let mut evaluator = Evaluator::new(&setup.problem, budget);
        let mut rng = ChaCha8Rng::seed_from_u64(30);
        let output = sqp.solve(&mut evaluator, &mut rng, &[start.to_vec()]);
        let z = output
            .candidates
            .first()
            .cloned()
            .unwrap_or_else(|| start.to_vec());
        setup.problem.design(&z)
    }

    /// Adds samples (those not within 1e-9 degrees of one already there).
    pub fn add_samples(&mut self, more: &Samples) {
        for (set, new) in [
            (&mut self.samples.left, &more.left),
            (&mut self.samples.right, &more.right),
        ] {
            for &d in new {
                if set.iter().all(|&s| (s - d).abs() > 1e-9) {
                    set.push(d);
                }
            }
        }
    }

    /// A multistart: the minimax solver from the least-squares multistart's starts.
    pub fn multistart(&mut self, starts: usize, seed: u64) -> Option<Incumbent> {
        let setup = self.setup;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut best: Option<Incumbent> = None;
        for k in 0..starts {
            let z = if k == 0 {
                setup.problem.free_part(&Setup::mid(&setup.root))
            } else {
                setup.problem.random_point(&mut rng)
            };
            let start = setup
                .problem
                .free_part(&LeastSquares::local_run(setup, &z, 20_000));
            let design = Self::local_run(setup, &start, 40_000);
            if let Some((candidate, samples)) = Self::incumbent_at(setup, &design) {
                self.add_samples(&samples);
                if best
                    .as_ref()
                    .is_none_or(|b| candidate.value.hi < b.value.hi)
                {
                    best = Some(candidate);
                }
            }
        }
        best
    }
}

fn both(setup: &Setup) -> bool {
    setup.objective.settings().turns == Turns::Both
}

/// `Lambda_A = -delta_oA(d_max)` (degrees), as the objective computes its last right-turn
/// precision point.
fn lambda_a(setup: &Setup) -> f64 {
    let vehicle = setup.objective.vehicle();
    -vehicle
        .ackermann_outer_rad(vehicle.max_inner_deg.to_radians())
        .to_degrees()
}

/// `sup |e|` over `[lo, hi]` by one-dimensional branch and bound on the enclosures `e(I)` (`None`:
/// the interval holds no point of the domain): an enclosure of the supremum and the least `lo`
/// of an interval kept. Intervals narrower than 1e-10 degrees are not split.
fn continuum_max(lo: f64, hi: f64, e: impl Fn(Interval) -> Option<Interval>) -> (Interval, f64) {
    use std::collections::BinaryHeap;
    /// An interval keyed by the upper bound of `|e|` over it.
    struct Piece(f64, Interval);
    impl PartialEq for Piece {
        fn eq(&self, other: &Piece) -> bool {
            self.0.total_cmp(&other.0).is_eq()
        }
    }
    impl Eq for Piece {}
    impl PartialOrd for Piece {
        fn partial_cmp(&self, other: &Piece) -> Option<std::cmp::Ordering> {
            Some(self.cmp(other))
        }
    }
    impl Ord for Piece {
        fn cmp(&self, other: &Piece) -> std::cmp::Ordering {
            self.0.total_cmp(&other.0)
        }
    }
    let mut open = BinaryHeap::new();
    let (mut best, mut least) = (0.0f64, f64::INFINITY);
    let mut consider = |i: Interval, open: &mut BinaryHeap<Piece>, best: &mut f64| {
        if let Some(v) = e(i) {
            least = least.min(i.lo);
            if let Some(m) = e(Interval::point(i.mid())) {
                *best = best.max(mig(m));
            }
            open.push(Piece(mag(v), i));
        }
    };
    let pieces = 64;
    for k in 0..pieces {
        let a = lo + (hi - lo) * k as f64 / pieces as f64;
        let b = if k + 1 == pieces {
            hi
        } else {
            lo + (hi - lo) * (k + 1) as f64 / pieces as f64
        };
        consider(Interval::new(a, b), &mut open, &mut best);
    }
    let mut steps = 0;
    let mut top = best;
    while let Some(Piece(ub, i)) = open.pop() {
        top = ub.max(best);
        if ub <= best + CONTINUUM_RESOLUTION_DEG || i.width() < 1e-10 || steps > 200_000 {
            break;
        }
        steps += 1;
        let m = i.mid();
        consider(Interval::new(i.lo, m), &mut open, &mut best);
        consider(Interval::new(m, i.hi), &mut open, &mut best);
        top = best;
    }
    (Interval::new(best, top.max(best)), least)
}

/// Every assembly row `<= 0` and floor term `<= FLOOR_TOLERANCE` over `[from, to]` and at the
/// precision points, proved by bisection of angle intervals.
fn feasible(setup: &Setup, point: &DesignBox, from: f64, to: f64) -> bool {
    let model = &setup.model;
    let ok = |i: Interval| {
        let at = model.at(point, i);
        at.rows.iter().all(|g| g.hi <= 0.0) && at.floor.iter().all(|q| q.hi <= FLOOR_TOLERANCE)
    };
    if !setup
        .objective
        .precision_deg()
        .iter()
        .all(|&d| ok(Interval::point(d)))
    {
        return false;
    }
    let mut stack: Vec<Interval> = (0..64)
        .map(|k| {
            let a = from + (to - from) * k as f64 / 64.0;
            let b = if k == 63 {
                to
            } else {
                from + (to - from) * (k + 1) as f64 / 64.0
            };
            Interval::new(a, b)
        })
        .collect();
    let mut steps = 0;
    while let Some(i) = stack.pop() {
        if ok(i) {
            continue;
        }
        steps += 1;
        if i.width() < 1e-9 || steps > 100_000 {
            return false;
        }
        let m = i.mid();
        stack.push(Interval::new(i.lo, m));
        stack.push(Interval::new(m, i.hi));
    }
    true
}

/// The local maxima of `|eps|` on the dense sweep, polished by golden-section search on the
/// interval model's midpoint values: left-turn angles and right-turn left-wheel angles.
fn local_maxima(setup: &Setup, point: &DesignBox, sweep: &sweep_error::DenseSweep) -> Samples {
    let model = &setup.model;
    let d_max = setup.objective.vehicle().max_inner_deg;
    let left_error = |d: f64| {
        let delta = Interval::point(d);
        model
            .error_of(delta, model.at(point, delta).outer_deg)
            .mid()
            .abs()
    };
    let right_error = |l: f64| {
        let iota = -model.at(point, Interval::point(l)).outer_deg;
        if iota.hi < 0.0 || iota.lo > d_max {
            return 0.0;
        }
        (model.ackermann_deg(iota) + Interval::point(l)).mid().abs()
    };
    let mut samples = Samples::default();
    for (turn, set) in [(Turn::Left, 0), (Turn::Right, 1)] {
        let points: Vec<_> = sweep.samples.iter().filter(|s| s.turn == turn).collect();
        for j in 0..points.len() {
            let e = points[j].error_deg.abs();
            let before = j
                .checked_sub(1)
                .map_or(f64::NEG_INFINITY, |k| points[k].error_deg.abs());
            let after = points
                .get(j + 1)
                .map_or(f64::NEG_INFINITY, |p| p.error_deg.abs());
            if e < before || e < after {
                continue;
            }
            let lo = j
                .checked_sub(1)
                .map_or(points[j].left_deg, |k| points[k].left_deg);
            let hi = points.get(j + 1).map_or(points[j].left_deg, |p| p.left_deg);
            let (a, b) = (lo.min(hi), lo.max(hi));
            let f = |d: f64| {
                if set == 0 {
                    left_error(d)
                } else {
                    right_error(d)
                }
            };
            let d = golden_max(a, b, f);
            let clamp = |d: f64| {
                if set == 0 {
                    d.clamp(0.0, d_max)
                } else {
                    d.clamp(lambda_a(setup), -1e-9)
                }
            };
            if set == 0 {
                samples.left.push(clamp(d));
            } else if d >= lambda_a(setup) {
                samples.right.push(clamp(d));
            }
        }
    }
    samples
}

/// The maximizer of `f` on `[a, b]` by golden-section search (60 steps), or an end if larger.
fn golden_max(a: f64, b: f64, f: impl Fn(f64) -> f64) -> f64 {
    if b <= a {
        return a;
    }
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut lo, mut hi) = (a, b);
    for _ in 0..60 {
        let x1 = hi - r * (hi - lo);
        let x2 = lo + r * (hi - lo);
        if f(x1) >= f(x2) {
            hi = x2;
        } else {
            lo = x1;
        }
    }
    let m = 0.5 * (lo + hi);
    [a, m, b]
        .into_iter()
        .max_by(|x, y| f(*x).total_cmp(&f(*y)))
        .unwrap_or(m)
}

impl Bounder for Minimax<'_> {
    fn bound(&mut self, x: &DesignBox) -> (Bound, Option<usize>) {
        (Self::lower(self.setup, &self.samples, x), None)
    }

    fn try_box(
        &mut self,
        x: &DesignBox,
        local: bool,
        best: Option<&Incumbent>,
    ) -> Option<Incumbent> {
        let upper = best.map_or(f64::INFINITY, |b| b.value.hi);
        let mid = Setup::mid(x);
        // The midpoint's dense sweep and a local run cost hundreds of bounds: only in the boxes
        // the search marks for local runs.
        if !local || self.local_runs >= 12 {
            return None;
        }
        self.local_runs += 1;
        let mut candidates = Vec::new();
        let sweep = sweep_error::dense_sweep(&self.setup.objective, &mid);
        if sweep.penalty == 0.0 && sweep.max_abs_deg < upper - 1e-6 {
            candidates.push(mid);
        }
        let z = self.setup.problem.free_part(&mid);
        candidates.push(Self::local_run(self.setup, &z, 10_000));
        let mut found: Option<Incumbent> = None;
        for design in candidates {
            let current = found.as_ref().map_or(upper, |f| f.value.hi);
            if let Some((candidate, samples)) = Self::incumbent_at(self.setup, &design)
                && candidate.value.hi < current
            {
                self.add_samples(&samples);
                found = Some(candidate);
            }
        }
        found
    }

    fn close_enough(&self, lower: f64, upper: f64) -> bool {
        upper - lower <= MINIMAX_GAP_DEG
    }
}
