//! Solvers: the same objective minimized several ways on equal evaluation budgets (docs/solvers.md).
//!
//! Solvers know nothing of files, manifests or printing. Each sees a [`Problem`] (the objective
//! over the free design variables, in a box) only through an [`Evaluator`], which counts every
//! evaluation the same way for every solver (one per objective value, `n_free` per exact
//! Jacobian, docs/solvers.md), keeps the best point seen and its anytime trace, and tells the solver when
//! its budget is spent. A solver checks [`Evaluator::exhausted`] between its own iterations; it may
//! overshoot by at most one of its iterations, and what it used is always reported exactly.
//!
//! A dense-sweep evaluation (the structural error and the constraints at every sweep point, for
//! the minimax objective of docs/objective.md#minimax-over-the-dense-sweep) costs `ceil(m / n)` evaluations, `m` the sweep's points over
//! the turning directions the objective covers and `n` its precision points (20 for 401 / 21, and
//! for 802 / 41 with both turns): an evaluation of `F` is a pass over `n` points, so `m` points are
//! `m / n` passes. Its exact linearization costs `n_free` times as much, as an exact Jacobian of
//! `F` costs `n_free` evaluations (docs/solvers.md).

mod argmin_glue;
pub mod chain;
pub mod cmaes;
pub mod de;
pub mod ga;
pub mod nelder_mead;
pub mod pso;
pub mod random_search;
pub mod sqp;

use std::collections::BTreeMap;

use nalgebra::DVector;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::model::design::N_VARS;
use crate::model::sweep_error::{self, DenseSweep, SweepLinearization};
use crate::model::tolerance::{Adjust, FirstOrder, Tolerance};
use crate::model::{Breakdown, Design, Linearization, Objective};

/// The objective over the free design variables, within bounds.
#[derive(Debug, Clone)]
pub struct Problem {
    objective: Objective,
    /// Lower bounds of the free variables.
    lower: Vec<f64>,
    /// Upper bounds of the free variables.
    upper: Vec<f64>,
    /// Indices (in eq. 16) of the free variables.
    free: Vec<usize>,
    /// The full design with fixed values in place (free entries are overwritten).
    template: Design,
    /// The tolerance box of the built linkage (docs/tolerance.md), when the experiment has one:
    /// what `robust_minimax` is robust over.
    tolerance: Option<Tolerance>,
}

impl Problem {
    /// The problem of minimizing `objective` over the box `[lower, upper]` in the variables of its
    /// mechanism, with the variables in `fixed` (index in the union design vector -> value) held
    /// at their values; entries the mechanism does not have stay 0.
    pub fn new(
        objective: Objective,
        lower: &Design,
        upper: &Design,
        fixed: &BTreeMap<usize, f64>,
    ) -> Problem {
        // The mechanism's variables in the order of its `x` (the six-bar's: eq. 16).
        let free: Vec<usize> = objective
            .mechanism()
            .variables()
            .iter()
            .copied()
            .filter(|i| !fixed.contains_key(i))
            .collect();
        let mut template = [0.0; N_VARS];
        for (&i, &v) in fixed {
            template[i] = v;
        }
        Problem {
            objective,
            lower: free.iter().map(|&i| lower[i]).collect(),
            upper: free.iter().map(|&i| upper[i]).collect(),
            free,
            template,
            tolerance: None,
        }
    }

    /// The same problem with the tolerance box `tolerance`.
    pub fn with_tolerance(self, tolerance: Option<Tolerance>) -> Problem {
        Problem { tolerance, ..self }
    }

    /// The tolerance box, if the experiment has one.
    pub fn tolerance(&self) -> Option<&Tolerance> {
        self.tolerance.as_ref()
    }

    /// The objective.
    pub fn objective(&self) -> &Objective {
        &self.objective
    }

    /// The same variables and bounds with another objective (the objective at other angles).
    pub fn with_objective(&self, objective: Objective) -> Problem {
        Problem {
            objective,
            ..self.clone()
        }
    }

    /// Number of free variables.
    pub fn dimension(&self) -> usize {
        self.free.len()
    }

    /// Lower bounds of the free variables.
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }

    /// Upper bounds of the free variables.
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }

    /// The full design of a point in the free variables.
    pub fn design(&self, z: &[f64]) -> Design {
        debug_assert_eq!(z.len(), self.free.len());
        let mut x = self.template;
        for (&i, &v) in self.free.iter().zip(z) {
            x[i] = v;
        }
        x
    }

    /// The free variables of a full design.
    pub fn free_part(&self, x: &Design) -> Vec<f64> {
        self.free.iter().map(|&i| x[i]).collect()
    }

    /// A point uniform in the bounds.
    pub fn random_point(&self, rng: &mut ChaCha8Rng) -> Vec<f64> {
        self.lower
            .iter()
            .zip(&self.upper)
            .map(|(&lo, &hi)| rng.random_range(lo..=hi))
            .collect()
    }

    /// The next start of a multistart solver: a given start clamped into the bounds, or, once the
    /// given ones are used up (`None`), a point uniform in them.
    pub fn start(&self, given: Option<&Vec<f64>>, rng: &mut ChaCha8Rng) -> Vec<f64> {
        match given {
            Some(z) => self.clamp(z),
            None => self.random_point(rng),
        }
    }

    /// Indices (in the union design vector) of the free variables, in order.
    pub fn free(&self) -> &[usize] {
        &self.free
    }

    /// The point clamped into the bounds.
    pub fn clamp(&self, z: &[f64]) -> Vec<f64> {
        z.iter()
            .zip(self.lower.iter().zip(&self.upper))
            .map(|(&v, (&lo, &hi))| v.clamp(lo, hi))
            .collect()
    }

    /// True when every coordinate lies in its bounds.
    pub fn contains(&self, z: &[f64]) -> bool {
        z.iter()
            .zip(self.lower.iter().zip(&self.upper))
            .all(|(&v, (&lo, &hi))| v >= lo && v <= hi)
    }
}

/// One improvement of the best-so-far objective.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TracePoint {
    /// Evaluations used when the improvement was found (counting the evaluation that found it).
    pub evaluations: u64,
    /// The new best objective.
    pub objective: f64,
    /// The new best design.
    pub design: Design,
}

/// The residuals and constraints of the objective and their Jacobians in the free variables only.
#[derive(Debug, Clone, PartialEq)]
pub struct FreeLinearization {
    /// `F` at the point (`|residuals|^2`).
    pub objective: f64,
    /// The full linearization; its Jacobians keep only the free columns.
    pub linearization: Linearization,
}

/// The one way solvers evaluate the objective: counts evaluations, keeps the best point and the
/// anytime trace, and knows the budget.
#[derive(Debug, Clone)]
pub struct Evaluator<'a> {
    problem: &'a Problem,
    /// What it has counted and kept.
    tally: Tally,
}

/// What an [`Evaluator`] has counted and kept, without the problem: an external caller that owns
/// the problem (the Python package's `Problem`) keeps it between evaluations and lends it back to
/// an evaluator for each ([`Evaluator::attach`], [`Evaluator::detach`]), so every evaluation is
/// counted and recorded by the one code that counts a built-in solver's.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Tally {
    /// Evaluations after which [`Evaluator::exhausted`] is true (a chain lowers it per stage).
    limit: u64,
    used: u64,
    best: Option<(f64, Vec<f64>)>,
    /// A point the solver prefers as the run's result (see [`Evaluator::prefer`]).
    preferred: Option<(f64, Vec<f64>)>,
    /// What the solver certifies about the preferred point (see [`Evaluator::certify`]).
    certificate: Option<Certificate>,
    trace: Vec<TracePoint>,
}

impl Tally {
    /// Nothing counted yet, `budget` evaluations to go.
    pub fn new(budget: u64) -> Tally {
        Tally {
            limit: budget,
            ..Tally::default()
        }
    }

    /// Evaluations used.
    pub fn used(&self) -> u64 {
        self.used
    }

    /// The budget.
    pub fn limit(&self) -> u64 {
        self.limit
    }

    /// The best `F` and point (free variables) seen.
    pub fn best(&self) -> Option<(f64, &[f64])> {
        self.best.as_ref().map(|(v, z)| (*v, z.as_slice()))
    }
}

impl<'a> Evaluator<'a> {
    /// An evaluator that goes on from `tally` on `problem`.
    pub fn attach(problem: &'a Problem, tally: Tally) -> Evaluator<'a> {
        Evaluator { problem, tally }
    }

    /// What this evaluator has counted and kept.
    pub fn detach(self) -> Tally {
        self.tally
    }

    /// The run's outcome: its result (preferred, else best) and what was counted. A run that
    /// evaluated nothing still reports a design: the centre of the box, evaluated (and counted)
    /// here.
    pub fn outcome(mut self, stop: StopReason) -> Outcome {
        if self.best().is_none() {
            let problem = self.problem;
            let centre: Vec<f64> = problem
                .lower()
                .iter()
                .zip(problem.upper())
                .map(|(lo, hi)| 0.5 * (lo + hi))
                .collect();
            self.value(&centre);
        }
        let (objective, z) = self.result().expect("evaluated at least once");
        Outcome {
            design: self.problem.design(z),
            objective,
            evaluations: self.tally.used,
            stop,
            trace: self.tally.trace.clone(),
            certificate: self.tally.certificate,
        }
    }

    /// An evaluator with `budget` evaluations.
    pub fn new(problem: &'a Problem, budget: u64) -> Evaluator<'a> {
        Evaluator::attach(problem, Tally::new(budget))
    }

    /// The problem.
    pub fn problem(&self) -> &'a Problem {
        self.problem
    }

    /// `F` at a point of the free variables (which must lie in the bounds); counts one evaluation.
    pub fn value(&mut self, z: &[f64]) -> f64 {
        debug_assert!(self.problem.contains(z), "{z:?} is out of bounds");
        let x = self.problem.design(z);
        let value = self.problem.objective.value(&x);
        self.tally.used += 1;
        self.record(value, z, &x);
        value
    }

    /// `F` with its parts at a point (in the bounds); counts one evaluation, as [`Evaluator::value`].
    pub fn breakdown(&mut self, z: &[f64]) -> Breakdown {
        debug_assert!(self.problem.contains(z), "{z:?} is out of bounds");
        let x = self.problem.design(z);
        let breakdown = self.problem.objective.breakdown(&x);
        self.tally.used += 1;
        self.record(breakdown.objective, z, &x);
        breakdown
    }

    /// Residuals, constraints and their Jacobians in the free variables; counts `n_free`
    /// evaluations (what a forward-difference Jacobian would cost, docs/solvers.md) and records the value.
    pub fn linearize(&mut self, z: &[f64]) -> FreeLinearization {
        debug_assert!(self.problem.contains(z), "{z:?} is out of bounds");
        let x = self.problem.design(z);
        let mut lin = self.problem.objective.linearize(&x);
        let value = lin.residuals.norm_squared();
        self.tally.used += self.problem.dimension() as u64;
        self.record(value, z, &x);
        if self.problem.dimension() < N_VARS {
            lin.jacobian = lin.jacobian.select_columns(&self.problem.free);
            lin.constraint_jacobian = lin.constraint_jacobian.select_columns(&self.problem.free);
        }
        FreeLinearization {
            objective: value,
            linearization: lin,
        }
    }

    /// The cost of one dense-sweep evaluation, `ceil(m / n)` (docs/objective.md#minimax-over-the-dense-sweep; see the module docs).
    pub fn sweep_cost(&self) -> u64 {
        let objective = self.problem.objective();
        let settings = objective.settings();
        let directions = match settings.turns {
            crate::model::Turns::Left => 1,
            crate::model::Turns::Both => 2,
        };
        let points = (settings.sweep_points.max(2) * directions) as u64;
        points.div_ceil(objective.precision_deg().len().max(1) as u64)
    }

    /// The dense sweep at a point of the free variables (in the bounds); counts
    /// [`Evaluator::sweep_cost`] evaluations. It does not touch the best `F` or the trace.
    pub fn dense_sweep(&mut self, z: &[f64]) -> DenseSweep {
        debug_assert!(self.problem.contains(z), "{z:?} is out of bounds");
        self.tally.used += self.sweep_cost();
        sweep_error::dense_sweep(self.problem.objective(), &self.problem.design(z))
    }

    /// The first-order model of the adjusted nominal built linkage at `z`
    /// (docs/tolerance.md#the-robust-refinement): counts one dense sweep per built linkage it
    /// evaluates, `1 + 2n` for `n` built dimensions; records no value (it is not `F`).
    pub fn first_order(&mut self, z: &[f64], adjust: Adjust) -> FirstOrder {
        debug_assert!(self.problem.contains(z), "{z:?} is out of bounds");
        let built = self
            .problem
            .objective()
            .mechanism()
            .built_dimensions()
            .len();
        self.tally.used += FirstOrder::linkages(built) as u64 * self.sweep_cost();
        FirstOrder::of(self.problem.objective(), &self.problem.design(z), adjust)
    }

    /// The constraint rows of `z` (objective.rs's layout) at the points of `at`, an objective of
    /// this problem at other angles (a dense sweep's constraint angles,
    /// [`sweep_error::constraint_angles_deg`]); counts one dense sweep and one evaluation, what
    /// the values cost at that many points.
    pub fn constraints_at(&mut self, z: &[f64], at: &Objective) -> DVector<f64> {
        debug_assert!(self.problem.contains(z), "{z:?} is out of bounds");
        self.tally.used += self.sweep_cost() + 1;
        at.constraints(&self.problem.design(z))
    }

    /// The exact linearization of `sweep` (made at `z`) with the constraint rows at the precision
    /// points too, its Jacobians in the free variables only; counts `n_free` dense-sweep
    /// evaluations and `n_free` for the precision points.
    pub fn linearize_sweep(&mut self, z: &[f64], sweep: &DenseSweep) -> SweepLinearization {
        debug_assert!(self.problem.contains(z), "{z:?} is out of bounds");
        self.tally.used += self.problem.dimension() as u64 * (self.sweep_cost() + 1);
        let x = self.problem.design(z);
        let mut lin = sweep_error::linearize_sweep(self.problem.objective(), &x, sweep);
        if self.problem.dimension() < N_VARS {
            let free = &self.problem.free;
            lin.error_gradients = lin.error_gradients.select_columns(free);
            let l = &mut lin.linearization;
            l.jacobian = l.jacobian.select_columns(free);
            l.constraint_jacobian = l.constraint_jacobian.select_columns(free);
        }
        lin
    }

    fn record(&mut self, value: f64, z: &[f64], x: &Design) {
        if self
            .tally
            .best
            .as_ref()
            .is_none_or(|(best, _)| value < *best)
        {
            self.tally.best = Some((value, z.to_vec()));
            self.tally.trace.push(TracePoint {
                evaluations: self.tally.used,
                objective: value,
                design: *x,
            });
        }
    }

    /// Evaluations used so far.
    pub fn used(&self) -> u64 {
        self.tally.used()
    }

    /// True when the current limit is spent: the solver must stop after its current iteration.
    pub fn exhausted(&self) -> bool {
        self.tally.used >= self.tally.limit
    }

    /// The current limit.
    pub fn limit(&self) -> u64 {
        self.tally.limit()
    }

    /// Sets the limit (for a chain's stages); never below what is used.
    pub fn set_limit(&mut self, limit: u64) {
        self.tally.limit = limit;
    }

    /// The best objective and point (free variables) seen so far.
    pub fn best(&self) -> Option<(f64, &[f64])> {
        self.tally.best()
    }

    /// States the point (free variables) the solver prefers as the run's result, with its `F`
    /// (as [`Evaluator::value`] returned it): for a solver that ranks points by something other
    /// than `F` (the minimax variant of `sqp`, which minimizes the structural error of eq. 31).
    /// Counts nothing and leaves the best and the trace alone; a later call replaces it.
    pub fn prefer(&mut self, value: f64, z: &[f64]) {
        self.tally.preferred = Some((value, z.to_vec()));
        self.tally.certificate = None;
    }

    /// States what the solver certifies about its preferred point (after [`Evaluator::prefer`],
    /// which forgets any earlier certificate).
    pub fn certify(&mut self, certificate: Certificate) {
        self.tally.certificate = Some(certificate);
    }

    /// The certificate of the preferred point, if one was stated.
    pub fn certificate(&self) -> Option<Certificate> {
        self.tally.certificate
    }

    /// Forgets a stated preference and its certificate: a chain calls it before each stage, so
    /// only the last stage's preference decides the run's result.
    pub fn clear_preference(&mut self) {
        self.tally.preferred = None;
        self.tally.certificate = None;
    }

    /// The run's result: the preferred point if a solver stated one, else the best.
    pub fn result(&self) -> Option<(f64, &[f64])> {
        self.tally
            .preferred
            .as_ref()
            .map(|(v, z)| (*v, z.as_slice()))
            .or_else(|| self.best())
    }

    /// The anytime trace: one point per improvement, in order.
    pub fn trace(&self) -> &[TracePoint] {
        &self.tally.trace
    }
}

/// Why a solver stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum StopReason {
    /// The evaluation budget is spent.
    Budget,
    /// The solver converged and had nothing left to restart with.
    Converged,
    /// An external solver (the Python package's) returned before its budget was spent.
    Returned,
    /// An external solver raised an error; the run's result is its best design so far.
    Failed,
}

impl StopReason {
    /// The CSV spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            StopReason::Budget => "budget",
            StopReason::Converged => "converged",
            StopReason::Returned => "returned",
            StopReason::Failed => "error",
        }
    }
}

/// How many candidates a solver hands on (its best distinct points, [`SolverOutput::candidates`]):
/// enough for a following chain stage to restart from several basins, few enough to stay cheap.
pub const CANDIDATES: usize = 8;
/// What a solver minimizes, as `runs.csv` labels it (docs/solvers.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum ObjectiveKind {
    /// `F` of eq. 12.
    #[default]
    LeastSquares,
    /// The largest structural error (eq. 31) over the dense sweep among designs that assemble and
    /// meet the constraints at every sweep point (docs/manifest.md#sweep).
    Minimax,
    /// The first-order worst case over the tolerance box, largest over the dense sweep
    /// (docs/tolerance.md#the-robust-refinement).
    RobustMinimax,
}

impl ObjectiveKind {
    /// The CSV spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            ObjectiveKind::LeastSquares => "least_squares",
            ObjectiveKind::Minimax => "minimax",
            ObjectiveKind::RobustMinimax => "robust_minimax",
        }
    }
}

/// What a minimax solver certifies about its result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Certificate {
    /// The dense-sweep maximum minus the model maximum of the last step's QP at the result
    /// (degrees): how much the linearized problem still promised there (0 at a stationary point).
    pub gap_deg: f64,
    /// Local maxima of `|eps|` on the dense sweep within [`ACTIVE_EXTREMUM_TOLERANCE`] of the
    /// maximum (about `n_free + 1`, of alternating sign, at a healthy minimax optimum).
    pub active_extrema: usize,
}

impl Certificate {
    /// True when the gap certifies the result ([`gap_certifies`]).
    pub fn certified(&self) -> bool {
        gap_certifies(self.gap_deg)
    }
}

/// True when a certificate gap is within [`CERTIFICATE_TOLERANCE_DEG`] of zero: the linearized
/// problem neither promises a reduction at the result (a positive gap) nor had to give up error
/// to meet its linearized constraints there (a negative gap, the QP's maximum above `M`: the
/// result sits where the constraints' model pushes it off, not at a stationary point); both
/// vanish at a stationary point of the exchange (docs/solvers.md#sqp). A `NaN` gap (no QP solved
/// at the result) certifies nothing.
pub fn gap_certifies(gap_deg: f64) -> bool {
    gap_deg.abs() <= CERTIFICATE_TOLERANCE_DEG
}

/// The largest certificate gap (degrees) at which a minimax result is certified: the exchange's
/// stationarity test (`tolerance` times the merit, 1e-10 relative) leaves gaps below 1e-6 deg at
/// every stationary result of the committed runs; 1e-4 deg is far below any difference between
/// the optima the experiments compare (docs/solvers.md#sqp).
pub const CERTIFICATE_TOLERANCE_DEG: f64 = 1e-4;

/// Relative tolerance of an active extremum: `|eps| >= (1 - tolerance) max |eps|`.
pub const ACTIVE_EXTREMUM_TOLERANCE: f64 = 1e-3;

/// What a solver hands back besides what the [`Evaluator`] recorded.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverOutput {
    /// Why it stopped.
    pub stop: StopReason,
    /// Its best distinct points (free variables), best first, for a following chain stage to
    /// start from; at least the best point when any was evaluated.
    pub candidates: Vec<Vec<f64>>,
}

/// A solver: one entry point. `starts` are points (free variables, in bounds) to start from, best
/// first; a solver that takes one start uses the first and draws further starts from `rng`; an
/// empty slice means start from random points. A solver draws every random number from `rng`.
pub trait Solver {
    /// Minimizes through `evaluator` until its budget is spent (or the solver has converged with
    /// nothing left to try).
    fn solve(
        &self,
        evaluator: &mut Evaluator<'_>,
        rng: &mut ChaCha8Rng,
        starts: &[Vec<f64>],
    ) -> SolverOutput;

    /// What it minimizes (least squares unless it says otherwise).
    fn objective_kind(&self) -> ObjectiveKind {
        ObjectiveKind::LeastSquares
    }
}

/// The result of one run of a solver (or chain) on a problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The best design found (full, eq. 16).
    pub design: Design,
    /// Its objective.
    pub objective: f64,
    /// Evaluations used, exactly.
    pub evaluations: u64,
    /// Why it stopped.
    pub stop: StopReason,
    /// The anytime trace.
    pub trace: Vec<TracePoint>,
    /// What the solver certified about the design (a minimax solver), if anything.
    pub certificate: Option<Certificate>,
}

impl Outcome {
    /// The run's result as a trace point at its total evaluations: the last row of its trace in
    /// `trace.csv` and of its fixed-budget rows in `anytime.csv` (for a minimax solver its
    /// preferred design, whose `F` may exceed the best `F` seen).
    pub fn result_point(&self) -> TracePoint {
        TracePoint {
            evaluations: self.evaluations,
            objective: self.objective,
            design: self.design,
        }
    }
}

/// Runs `solver` on `problem` with `budget` evaluations and the generator `rng`.
pub fn run(solver: &dyn Solver, problem: &Problem, budget: u64, rng: &mut ChaCha8Rng) -> Outcome {
    let mut evaluator = Evaluator::new(problem, budget);
    let output = solver.solve(&mut evaluator, rng, &[]);
    evaluator.outcome(output.stop)
}
