//! Sequential local refinement by convex QPs solved by clarabel (docs/solvers.md), with multistart.
//!
//! # The step
//!
//! At an iterate `z` (the free variables) let `s_i = upper_i - lower_i` be each variable's range,
//! `S = diag(s)`, and write the step as `d = S u`, so that the trust-region radius `Delta` is a
//! fraction of each range. The linearization of the objective (eqs. 2, 12–15) gives the Ackermann
//! residuals `r_A` (eq. 2, one per precision point) with their Jacobian `J_A`, and the constraints
//! `c_i <= 0` with their Jacobian rows `C_i`: the assembly constraints `g_jk = l_j^2 - r_1^2` of
//! eq. 15 (three per precision point) and, when a floor is set, the transmission terms. Each
//! constraint is normalized by `n_i` (the squared link length `r_1^2` at `z` for an assembly
//! constraint, 1 for a transmission term) so that all rows are dimensionless.
//!
//! `least_squares` (the Gauss–Newton model of `F`, eq. 12, without the penalty residuals, which
//! vanish wherever the linkage assembles):
//!
//! ```text
//! minimize_{u, sigma}  1/2 |r_A + J_A S u|^2 + 1/2 mu |u|^2 + rho_s sigma
//! subject to           max(-Delta, (lower_i - z_i)/s_i) <= u_i <= min(Delta, (upper_i - z_i)/s_i)
//!                      (c_i + C_i S u) / n_i <= tau_i / n_i + sigma      (every constraint i)
//!                      sigma >= 0
//! ```
//!
//! `minimax` minimizes the largest structural error (eq. 31) over the dense sweep among designs
//! that meet every constraint there (docs/objective.md#minimax-over-the-dense-sweep), by the exchange method of `minimax.rs`: an
//! epigraph QP over an active set of sweep extrema, with the constraint rows of every sweep point
//! and the same elastic slack (its docs state the maths).
//!
//! The assembly target `tau_i` keeps the linkage assembling with a relative margin `m`
//! (`tau_i = -m n_i`), except where the current point already lies inside the margin band
//! (`-m n_i < c_i <= 0`), where the linearization only asks not to get worse (`tau_i = c_i`, so
//! `u = 0` stays feasible). The single elastic slack `sigma`, priced at `rho_s`, makes every QP
//! feasible: where the linearized constraints and the trust region cannot all hold (a point that
//! does not assemble, a small region), the step reduces the worst normalized violation as far as
//! the region allows instead of failing. `mu` is a tiny regularization that keeps `P` positive
//! definite.
//!
//! # Acceptance
//!
//! `least_squares` accepts on `rho = (F(z) - F(z + d)) / (m(0) - m(d))`, where `F` is the objective
//! (eq. 12) evaluated through the [`Evaluator`] and `m(d) = |r_A + J_A d|^2 + kappa sum_i
//! max(0, c_i + C_i d)^2` is the Gauss–Newton model of the whole `F` (eqs. 12–14 linearized;
//! `m(0) = F(z)`); `minimax.rs` states its own acceptance. The region grows by `grow`
//! after a good step (`rho > good_ratio` with the step on the region's boundary), shrinks by
//! `shrink` after a poor one (`rho < poor_ratio`) and after a rejected step (`rho < accept_ratio`)
//! or a QP that clarabel does not solve (a status other than `Solved` / `AlmostSolved`).
//!
//! A local run has converged when the radius falls below `min_radius`, or when the predicted
//! reduction is below `tolerance` times the merit and the step lies inside the region (the model
//! is stationary), or (`least_squares`) when the region is below `stall_radius` and a step on its
//! boundary predicts no reduction at all (the step stalls: the linearized constraints cannot be
//! met with their margin, and a smaller region only repeats that, one QP per shrink, down to
//! `min_radius`; on `transmission` (1, -1, -1) about a quarter of all QPs were such shrinks).
//! A least-squares local run is abandoned (cheap restarts; the `abandon_*` settings) when its `F`
//! trails the best found by more than `abandon_margin` and either its region is below
//! `abandon_radius` or its `F` fell by less than `abandon_progress` over the last
//! `abandon_window` steps; or when it has stalled (its `F` fell by less than `stall_progress`
//! over the window) whatever the best. Then the solver restarts from the next start handed in (up to `starts` of them), then
//! from random points drawn from the run's generator, until the budget is spent.
//! In `minimax` mode each start is first refined by `least_squares` (the smooth problem, whose
//! optimum is a good start for the nonsmooth one) and then by the exchange.
//!
//! Costs: one linearization is `n_free` evaluations, each trial point one. A rejected step reuses
//! the linearization. The solver checks [`Evaluator::exhausted`] before every linearization and
//! every trial point, so it overshoots its budget by less than one step (`n_free + 1`).
//!
//! # Clarabel settings
//!
//! The QPs are tiny and dense (at most 8 variables, tens of rows), so clarabel's per-QP cost is set-up
//! and its KKT solves. One setting differs from clarabel 0.11's defaults, chosen by instruction
//! counts (`valgrind --tool=callgrind`, one `sqp` run at a budget of 2e4 under the 35-degree
//! transmission floor of `experiments/transmission.toml`, configurations (-1, -1, -1) and
//! (1, -1, -1)):
//!
//! - `iterative_refinement_enable = false`: 6.17e9 -> 4.09e9 instructions on (-1, -1, -1) and
//!   16.1e9 -> 10.7e9 on (1, -1, -1) (-33 %); on the paper problem (-1, -1, -1), where most steps
//!   are closed-form, 0.88e9 -> 0.65e9 for the whole run (both changes here). The KKT systems are so small that the static
//!   regularization (1e-8) barely perturbs the search direction, and clarabel's termination tests
//!   the true residuals, so every accepted solution still meets the default tolerances
//!   (`tol_gap_abs/rel = 1e-8`, `tol_feas = 1e-8`); on 10 replicates of (-1, -1, -1) and
//!   (1, -1, -1) at 1e5 the success counts (within 0.1 % of the best F) of both the paper and the
//!   transmission problems are unchanged (10/10 each); the best F agree to 10 digits, except on
//!   transmission (1, -1, -1), 0.01604395822 -> 0.01604395183 (a better optimum found).
//!
//! The QP's matrices are written straight into clarabel's CSC arrays (column by column from a
//! dense `A`) instead of triplets that clarabel sorts: 6.39e9 -> 6.17e9 instructions on
//! (-1, -1, -1) with identical results (the figures above are on top of this).
//!
//! Measured and left at the default: `presolve_enable = false` (no change: no row has an infinite
//! right-hand side to remove), `max_iter = 50` (no change: no QP needs that many iterations),
//! `equilibrate_enable = false` (+10 %), `equilibrate_max_iter = 3` (+34 %: more interior-point
//! iterations), `iterative_refinement_max_iter` 1 or 2 instead of off (-13 %, -3 %), and looser gap
//! tolerances (1e-7: +2 % with refinement off, and a change of what the QP computes). One solver
//! reused across the QPs of a local run (clarabel's `update_*`) is not used: `update_P` /
//! `update_A` keep the sparsity pattern of the solver's set-up, while constraint generation (below)
//! gives every QP its own rows; keeping every row to fix the pattern would cost about 2.3 us per
//! row per QP to save the set-up (`DefaultSolver::new`, with the AMD ordering and the symbolic
//! factorization: at most 16 % of the QPs' instructions).
//!
//! # Constraint generation
//!
//! Most constraint rows do not bind at a step's solution (hundreds of rows under a transmission
//! floor, `turns = "both"`: three assembly and four transmission rows per precision point), and
//! clarabel's cost per QP grows with its rows (measured: about 45 us plus 2.3 us per row, 11–12
//! interior-point iterations). So `qp.rs` solves each step's QP by constraint generation: a QP
//! with a working subset `W` of the rows is a relaxation of the QP with all of them (a larger
//! feasible set, the same objective), so when its solution `v_W` meets every row left out
//! (within `ROW_TOLERANCE`, of the order of clarabel's own feasibility tolerance) it is feasible
//! for the full QP and no worse than its optimum: it is the full QP's solution. Otherwise the
//! rows it violates most join `W` and clarabel solves again; rows only join, so this ends after
//! finitely many solves. `W` starts from the rows the box optimum (the closed-form step of
//! `least_squares.rs`) violates, the most violated first, or from the rows the current point
//! violates most (minimax); at most `ROWS_ADDED = 10` rows join per solve. On one `sqp` run of
//! `transmission` (1, -1, -1) at a budget of 2e4 the QPs went from 100 rows on average (all rows
//! that can bind) to 25, with 1.5 clarabel solves per step, and the run from 2.1 s to 1.0 s of
//! CPU (minimum of two); tested against the one-QP reference (every row) on random steps.
//!
//! # Files
//!
//! `qp.rs` assembles and solves the QP of one step (bounds, trust region, constraint rows and any
//! extra rows such as the minimax epigraph); `trust_region.rs` is the least-squares trust-region
//! loop; `least_squares.rs` and `minimax.rs` are the two objectives' steps and runs (the exchange
//! keeps its own loop: it accepts on the dense sweep and rebuilds its active set there).

mod lagrangian;
mod least_squares;
mod minimax;
mod qp;
mod robust;
mod trust_region;

pub use least_squares::{LeastSquaresStep, StepMethod, StepPath};

use rand_chacha::ChaCha8Rng;
use serde::Deserialize;

use super::{
    Evaluator, FreeLinearization, ObjectiveKind, Problem, Solver, SolverOutput, StopReason,
};

/// What each step minimizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SqpObjective {
    /// The Gauss–Newton model `1/2 |r + J d|^2` of the residuals (the objective `F`).
    #[default]
    LeastSquares,
    /// `max_j |eps_j|` over the dense sweep among designs that meet every constraint there
    /// (docs/objective.md#minimax-over-the-dense-sweep), by the exchange method of `minimax.rs` (the metric the paper reports).
    Minimax,
    /// `max_k (|eps_k| + sum_j |d eps_k / d p_j| tol_j)` over the dense sweep of the adjusted
    /// nominal built linkage, `p` its built dimensions within the problem's tolerance box
    /// (docs/tolerance.md#the-robust-refinement), by the same exchange (`robust.rs`).
    RobustMinimax,
}

/// Settings of [`Sqp`].
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SqpSettings {
    /// What each step minimizes.
    pub objective: SqpObjective,
    /// Initial trust-region radius (infinity norm) as a fraction of each variable's range
    /// (default 0.1; in `(0, max_radius]`).
    pub initial_radius: f64,
    /// Starts taken from a previous chain stage's best distinct designs (default 3).
    pub starts: usize,
    /// Largest trust-region radius, as a fraction of each range (default 0.5; in `(0, 1]`).
    pub max_radius: f64,
    /// A local run has converged when the radius falls below this (default 1e-9; in
    /// `(0, initial_radius)`).
    pub min_radius: f64,
    /// Smallest ratio of actual to predicted reduction for which a step is accepted (default
    /// 1e-4; in `[0, poor_ratio)`).
    pub accept_ratio: f64,
    /// Below this ratio the region shrinks (default 0.25; in `(accept_ratio, good_ratio)`).
    pub poor_ratio: f64,
    /// Above this ratio, with the step on the region's boundary, the region grows (default 0.75;
    /// in `(poor_ratio, 1)`).
    pub good_ratio: f64,
    /// Factor by which the region grows (default 2; `> 1`).
    pub grow: f64,
    /// Factor by which the region shrinks (default 0.25; in `(0, 1)`).
    pub shrink: f64,
    /// Assembly margin: the linearized constraints ask `g <= -margin r_1^2`, a fraction of the
    /// squared link length (default 1e-6; in `[0, 0.5]`).
    pub margin: f64,
    /// Price `rho_s` of the elastic slack of the linearized constraints (default 1e4; finite,
    /// `> 0`).
    pub slack_penalty: f64,
    /// Relative predicted reduction below which the model is stationary (default 1e-10; in
    /// `[0, 1)`).
    pub tolerance: f64,
    /// Regularization `mu` of the step (default 1e-10; finite, `>= 0`).
    pub regularization: f64,
    /// Minimax: price `rho_v` (degrees per unit of `sqrt(P)` at the sweep points) of a constraint
    /// violation in the merit (default 1e3; finite, `> 0`).
    pub violation_price: f64,
    /// Minimax: the exchange's band `delta`: local maxima of `|eps|` above `(1 - delta) M` enter
    /// the active set (default 0.5; in `(0, 1]`).
    pub exchange_band: f64,
    /// Cheap restarts (`least_squares` only): a local run whose trust region has shrunk below
    /// this radius while its `F` is still above the best `F` found so far by more than
    /// `abandon_margin` is abandoned for the next start (default 1e-3; in `[0, initial_radius]`;
    /// 0 never abandons).
    pub abandon_radius: f64,
    /// The relative margin by which a local run must trail the best `F` to be abandoned
    /// (default 0.01; finite, `>= 0`).
    pub abandon_margin: f64,
    /// Cheap restarts (`least_squares` only): a local run whose `F` fell by less than
    /// `abandon_progress` (relative) over its last `abandon_window` steps while it is still
    /// above the best `F` by more than `abandon_margin` is abandoned for the next start (default
    /// 50; 0 never abandons so). Such runs crawl along the boundary of the region where the
    /// linkage assembles: the linearized assembly constraint keeps each step tangent to it, the
    /// curved boundary limits the region to small steps, and on `paper` (-1, -1, 1), (-1, 1, 1),
    /// (1, -1, 1), (1, 1, 1) and (1, 1, -1) (four replicates each, 1e5 evaluations) the steps
    /// after that point were 42 % of all steps and 69 % of the QPs, and 3 of those 4671 local
    /// runs ended within 0.1 % of the best `F` found by then.
    pub abandon_window: usize,
    /// The relative fall of `F` over `abandon_window` steps below which a run crawls (default
    /// 0.02; in `[0, 1)`).
    pub abandon_progress: f64,
    /// A stalled run (`least_squares` only): a local run whose `F` fell by less than this
    /// (relative) over its last `abandon_window` steps is abandoned even when it holds the best
    /// `F`, which it keeps (default 1e-4; in `[0, 1)`; 0 never). Two kinds of run stalled through
    /// a whole budget: on `symmetric` (-1, 1, -1) a first local run crawled at a radius of 1e-7,
    /// its `F` falling by about 2e-6 per 50 steps, ending at F = 5.39 where every other run found
    /// 0.0144; on `paper-fore-aft` (1, -1, -1) four of 30 runs took Gauss–Newton steps inside a
    /// region of 0.4, each predicting and gaining 1.02e-10 of F (just above `tolerance`), ending at
    /// F = 0.430 where the others found 0.00140. Runs that still converge slowly to the best, as
    /// on `paper-fore-aft` (-1, -1, -1) at a radius of 4e-4, fall by about 2 % per 50 steps
    /// (abandoning them at `abandon_progress` cost 6 of 30 `ga+sqp` successes there).
    pub stall_progress: f64,
    /// A stalled step (`least_squares` only): once the trust region is smaller than this, a QP
    /// step on the region's boundary whose predicted reduction is not positive ends the local
    /// run as converged instead of shrinking the region down to `min_radius` (default 1e-3; in
    /// `[0, initial_radius]`; 0 always shrinks). Such steps cost no evaluation but one QP each;
    /// they come where the linearized constraints cannot be met with the margin inside the region
    /// (a point a hair outside the transmission floor), and a smaller region does not change that.
    pub stall_radius: f64,
}

impl Default for SqpSettings {
    fn default() -> Self {
        SqpSettings {
            objective: SqpObjective::LeastSquares,
            initial_radius: 0.1,
            starts: 3,
            max_radius: 0.5,
            min_radius: 1e-9,
            accept_ratio: 1e-4,
            poor_ratio: 0.25,
            good_ratio: 0.75,
            grow: 2.0,
            shrink: 0.25,
            margin: 1e-6,
            slack_penalty: 1e4,
            tolerance: 1e-10,
            regularization: 1e-10,
            violation_price: 1e3,
            exchange_band: 0.5,
            abandon_radius: 1e-3,
            abandon_margin: 0.01,
            abandon_window: 50,
            abandon_progress: 0.02,
            stall_progress: 1e-4,
            stall_radius: 1e-3,
        }
    }
}

impl SqpSettings {
    /// Checks every setting's range; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        fn check(name: &str, value: f64, ok: bool, range: &str) -> Result<(), String> {
            if value.is_finite() && ok {
                Ok(())
            } else {
                Err(format!("{name}: {value} must be {range}"))
            }
        }
        let s = self;
        check(
            "max_radius",
            s.max_radius,
            s.max_radius > 0.0 && s.max_radius <= 1.0,
            "in (0, 1]",
        )?;
        check(
            "initial_radius",
            s.initial_radius,
            s.initial_radius > 0.0 && s.initial_radius <= s.max_radius,
            &format!("in (0, max_radius = {}]", s.max_radius),
        )?;
        check(
            "min_radius",
            s.min_radius,
            s.min_radius > 0.0 && s.min_radius < s.initial_radius,
            &format!("in (0, initial_radius = {})", s.initial_radius),
        )?;
        check(
            "accept_ratio",
            s.accept_ratio,
            s.accept_ratio >= 0.0 && s.accept_ratio < s.poor_ratio,
            &format!("in [0, poor_ratio = {})", s.poor_ratio),
        )?;
        check(
            "poor_ratio",
            s.poor_ratio,
            s.poor_ratio > 0.0 && s.poor_ratio < s.good_ratio,
            &format!("in (0, good_ratio = {})", s.good_ratio),
        )?;
        check(
            "good_ratio",
            s.good_ratio,
            s.good_ratio > 0.0 && s.good_ratio < 1.0,
            "in (0, 1)",
        )?;
        check("grow", s.grow, s.grow > 1.0, "greater than 1")?;
        check(
            "shrink",
            s.shrink,
            s.shrink > 0.0 && s.shrink < 1.0,
            "in (0, 1)",
        )?;
        check(
            "margin",
            s.margin,
            s.margin >= 0.0 && s.margin <= 0.5,
            "in [0, 0.5]",
        )?;
        check(
            "slack_penalty",
            s.slack_penalty,
            s.slack_penalty > 0.0,
            "positive",
        )?;
        check(
            "tolerance",
            s.tolerance,
            s.tolerance >= 0.0 && s.tolerance < 1.0,
            "in [0, 1)",
        )?;
        check(
            "abandon_radius",
            s.abandon_radius,
            s.abandon_radius >= 0.0 && s.abandon_radius <= s.initial_radius,
            &format!("in [0, initial_radius = {}]", s.initial_radius),
        )?;
        check(
            "stall_radius",
            s.stall_radius,
            s.stall_radius >= 0.0 && s.stall_radius <= s.initial_radius,
            &format!("in [0, initial_radius = {}]", s.initial_radius),
        )?;
        check(
            "abandon_margin",
            s.abandon_margin,
            s.abandon_margin >= 0.0,
            "non-negative",
        )?;
        check(
            "abandon_progress",
            s.abandon_progress,
            s.abandon_progress >= 0.0 && s.abandon_progress < 1.0,
            "in [0, 1)",
        )?;
        check(
            "stall_progress",
            s.stall_progress,
            s.stall_progress >= 0.0 && s.stall_progress < 1.0,
            "in [0, 1)",
        )?;
        check(
            "regularization",
            s.regularization,
            s.regularization >= 0.0,
            "non-negative",
        )?;
        check(
            "violation_price",
            s.violation_price,
            s.violation_price > 0.0,
            "positive",
        )?;
        check(
            "exchange_band",
            s.exchange_band,
            s.exchange_band > 0.0 && s.exchange_band <= 1.0,
            "in (0, 1]",
        )?;
        Ok(())
    }
}

/// Sequential QP refinement with multistart.
#[derive(Debug, Clone, PartialEq)]
pub struct Sqp {
    /// Its settings.
    pub settings: SqpSettings,
}

/// Two local optima closer than this (infinity norm, as a fraction of each range) are one.
const DISTINCT: f64 = 1e-4;

/// Where one local run ([`Sqp::refine`]) ended.
#[derive(Debug, Clone)]
pub struct Refinement {
    /// The final iterate (free variables).
    pub z: Vec<f64>,
    /// `F` there.
    pub value: f64,
    /// Its merit, `F`.
    pub merit: f64,
    /// QPs solved (steps tried, accepted or not).
    pub steps: usize,
    /// True when the run converged (rather than ran out of budget or was abandoned).
    pub converged: bool,
    /// The linearization at `z`, when one was made there.
    lin: Option<FreeLinearization>,
}

impl Sqp {
    /// The ranges `s_i` of the free variables.
    fn ranges(problem: &Problem) -> Vec<f64> {
        problem
            .lower()
            .iter()
            .zip(problem.upper())
            .map(|(lo, hi)| hi - lo)
            .collect()
    }

    /// One least-squares local run from `start` (clamped into the bounds) to convergence; stops
    /// early when the budget is spent. (In `minimax` mode every start is refined by it before the
    /// exchange of `minimax.rs`.)
    pub fn refine(&self, evaluator: &mut Evaluator<'_>, start: &[f64]) -> Refinement {
        let start = evaluator.problem().clamp(start);
        self.least_squares_run(evaluator, start)
    }
}

/// Adds a local optimum to the candidates (sorted by merit, distinct).
fn add_candidate(candidates: &mut Vec<(f64, Vec<f64>)>, ranges: &[f64], merit: f64, z: &[f64]) {
    if !merit.is_finite() {
        return;
    }
    let close = |other: &[f64]| {
        other
            .iter()
            .zip(z)
            .zip(ranges)
            .all(|((a, b), s)| (a - b).abs() <= DISTINCT * s.max(f64::MIN_POSITIVE))
    };
    if let Some(i) = candidates.iter().position(|(_, other)| close(other)) {
        if merit < candidates[i].0 {
            candidates.remove(i);
        } else {
            return;
        }
    }
    let at = candidates.partition_point(|(m, _)| *m <= merit);
    candidates.insert(at, (merit, z.to_vec()));
    candidates.truncate(super::CANDIDATES);
}

impl Solver for Sqp {
    /// Multistart until the budget is spent: the starts handed in (up to `starts`), then random
    /// points. In a chain that is the stage's share: its random restarts are what find a narrow
    /// best basin that the previous stage missed (the six-bar's and the rack's under alignment,
    /// docs/solvers.md#chains).
    fn solve(
        &self,
        evaluator: &mut Evaluator<'_>,
        rng: &mut ChaCha8Rng,
        starts: &[Vec<f64>],
    ) -> SolverOutput {
        let problem = evaluator.problem();
        if problem.dimension() == 0 {
            // Nothing to move: one evaluation of the only point (a linearization would be free,
            // and multistart would never spend the budget).
            if !evaluator.exhausted() {
                evaluator.value(&[]);
            }
            return SolverOutput {
                stop: StopReason::Converged,
                candidates: vec![Vec::new()],
            };
        }
        if self.settings.objective != SqpObjective::LeastSquares {
            return self.solve_minimax(evaluator, rng, starts);
        }
        let ranges = Self::ranges(problem);
        let mut given = starts.iter().take(self.settings.starts);
        let mut candidates: Vec<(f64, Vec<f64>)> = Vec::new();
        while !evaluator.exhausted() {
            let start = problem.start(given.next(), rng);
            let local = self.refine(evaluator, &start);
            add_candidate(&mut candidates, &ranges, local.merit, &local.z);
        }
        let mut candidates: Vec<Vec<f64>> = candidates.into_iter().map(|(_, z)| z).collect();
        if candidates.is_empty()
            && let Some((_, best)) = evaluator.best()
        {
            candidates.push(best.to_vec());
        }
        SolverOutput {
            stop: StopReason::Budget,
            candidates,
        }
    }

    fn objective_kind(&self) -> ObjectiveKind {
        match self.settings.objective {
            SqpObjective::LeastSquares => ObjectiveKind::LeastSquares,
            SqpObjective::Minimax => ObjectiveKind::Minimax,
            SqpObjective::RobustMinimax => ObjectiveKind::RobustMinimax,
        }
    }
}
