//! The sequential-QP solver against real values: the published near-optimum, the minimax variant,
//! infeasible linearizations, determinism, the budget and the settings' ranges.

mod common;

use std::collections::BTreeMap;
use std::time::Instant;

use common::*;
use steerbench::model::{Configuration, metrics};
use steerbench::solve::sqp::{Sqp, SqpObjective, SqpSettings};
use steerbench::solve::{Evaluator, Outcome, Problem, Solver, run};

/// The published near-optimum's objective (issue 2).
const PUBLIC_F: f64 = 3.5879e-05;

fn sqp(objective: SqpObjective) -> Sqp {
    Sqp {
        settings: SqpSettings {
            objective,
            ..SqpSettings::default()
        },
    }
}

/// Runs `solver` from `starts` and reports what [`run`] would report.
fn run_from(
    solver: &Sqp,
    problem: &Problem,
    budget: u64,
    seed: u64,
    starts: &[Vec<f64>],
) -> (Outcome, f64) {
    let mut evaluator = Evaluator::new(problem, budget);
    let output = solver.solve(&mut evaluator, &mut rng(seed), starts);
    assert!(!output.candidates.is_empty());
    let (objective, z) = evaluator.result().expect("evaluated");
    assert_eq!(
        output.candidates[0], z,
        "the reported point is the first candidate"
    );
    let best_f = evaluator.best().expect("evaluated").0;
    let outcome = Outcome {
        design: problem.design(z),
        objective,
        evaluations: evaluator.used(),
        stop: output.stop,
        trace: evaluator.trace().to_vec(),
        certificate: evaluator.certificate(),
    };
    (outcome, best_f)
}

#[test]
fn least_squares_reaches_the_published_near_optimum_from_it() {
    let problem = paper_problem();
    let (outcome, _) = run_from(
        &sqp(SqpObjective::LeastSquares),
        &problem,
        500,
        1,
        &[PUBLIC_DESIGN.to_vec()],
    );
    let m = metrics::evaluate(problem.objective(), &outcome.design, 401);
    assert!(
        outcome.objective <= PUBLIC_F * 1.001,
        "F = {:e}",
        outcome.objective
    );
    assert!(m.assembles);
    assert!((m.max_err_deg - 0.129).abs() < 1e-3, "{}", m.max_err_deg);
}

#[test]
fn least_squares_refines_a_perturbed_public_design_to_it() {
    // 2 % of each range off the optimum in a fixed pattern: one local run must come back.
    let problem = paper_problem();
    let start: Vec<f64> = (0..6)
        .map(|i| {
            let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
            PUBLIC_DESIGN[i] + sign * 0.02 * (UPPER[i] - LOWER[i])
        })
        .collect();
    let start = problem.clamp(&start);
    let start_f = problem.objective().value(&problem.design(&start));
    let mut evaluator = Evaluator::new(&problem, 20_000);
    let local = sqp(SqpObjective::LeastSquares).refine(&mut evaluator, &start);
    assert!(local.converged);
    assert!(start_f > 10.0 * PUBLIC_F, "start F = {start_f:e}");
    assert!(local.value <= PUBLIC_F * 1.001, "F = {:e}", local.value);
}

#[test]
fn minimax_lowers_the_max_structural_error_below_least_squares() {
    let problem = paper_problem();
    let start = vec![PUBLIC_DESIGN.to_vec()];
    let (ls, _) = run_from(&sqp(SqpObjective::LeastSquares), &problem, 500, 1, &start);
    let ls_err = metrics::evaluate(problem.objective(), &ls.design, 401).max_err_deg;
    let (mm, best_f) = run_from(&sqp(SqpObjective::Minimax), &problem, 1_500, 1, &start);
    let m = metrics::evaluate(problem.objective(), &mm.design, 401);
    assert!(m.assembles);
    assert!(ls_err > 0.128, "{ls_err}");
    assert!(
        m.max_err_deg < ls_err - 0.02,
        "minimax {} vs least squares {ls_err}",
        m.max_err_deg
    );
    // The run reports the minimax design, not the design of least F the evaluator saw.
    assert!(
        mm.objective > best_f * 1.01,
        "{:e} {best_f:e}",
        mm.objective
    );
}

#[test]
fn minimax_result_is_what_run_reports() {
    let problem = paper_problem();
    let solver = sqp(SqpObjective::Minimax);
    let outcome = run(&solver, &problem, 3_000, &mut rng(5));
    let (again, best_f) = run_from(&solver, &problem, 3_000, 5, &[]);
    assert_eq!(outcome.design, again.design);
    assert!(outcome.objective >= best_f);
    let m = metrics::evaluate(problem.objective(), &outcome.design, 401);
    assert!(m.assembles, "{:?}", outcome.design);
}

/// A start in the bounds that does not assemble and at which some linearized constraint cannot
/// hold anywhere in a trust region of radius `radius`: `c_i - radius sum_j |C_ij| s_j > 0`.
fn infeasible_start(problem: &Problem, radius: f64) -> Vec<f64> {
    let mut rng = rng(11);
    for _ in 0..10_000 {
        let z = problem.random_point(&mut rng);
        let lin = problem.objective().linearize(&problem.design(&z));
        let reachable = |i: usize| -> f64 {
            (0..6)
                .map(|j| lin.constraint_jacobian[(i, j)].abs() * (UPPER[j] - LOWER[j]) * radius)
                .sum()
        };
        if (0..lin.constraints.len()).any(|i| lin.constraints[i] - reachable(i) > 0.0) {
            return z;
        }
    }
    panic!("no infeasible start found");
}

#[test]
fn an_infeasible_linearization_does_not_stop_the_run() {
    let problem = paper_problem();
    let radius = 1e-3;
    let start = infeasible_start(&problem, radius);
    let start_f = problem.objective().value(&problem.design(&start));
    let solver = Sqp {
        settings: SqpSettings {
            initial_radius: radius,
            ..SqpSettings::default()
        },
    };
    let mut evaluator = Evaluator::new(&problem, 3_000);
    let local = solver.refine(&mut evaluator, &start);
    assert!(local.steps > 1);
    assert!(
        local.value < 1e-3 * start_f,
        "F {:e} from {start_f:e}",
        local.value
    );
    // And the whole run from there keeps going to the budget and improves.
    let (outcome, _) = run_from(&solver, &problem, 3_000, 2, &[start]);
    assert!(outcome.evaluations >= 3_000);
    assert!(outcome.objective < 1e-3 * start_f);
}

#[test]
fn seeded_runs_are_deterministic() {
    let problem = paper_problem();
    let solver = sqp(SqpObjective::LeastSquares);
    let a = run(&solver, &problem, 1_500, &mut rng(7));
    let b = run(&solver, &problem, 1_500, &mut rng(7));
    let c = run(&solver, &problem, 1_500, &mut rng(8));
    assert_eq!(a, b);
    assert_ne!(a.design, c.design);
    assert_ne!(a.trace, c.trace);
}

#[test]
fn evaluations_stay_within_one_step_of_the_budget_and_are_reported() {
    let objective = paper_objective(Configuration::PAPER);
    let mut fixed = BTreeMap::new();
    fixed.insert(4, 0.0);
    let problems = [
        paper_problem(),
        Problem::new(objective, &LOWER, &UPPER, &fixed),
    ];
    for problem in &problems {
        let n = problem.dimension() as u64;
        for objective in [SqpObjective::LeastSquares, SqpObjective::Minimax] {
            for budget in [1, n - 1, n, n + 1, 50, 777] {
                let outcome = run(&sqp(objective), problem, budget, &mut rng(3));
                // One least-squares step is a linearization (n) and a trial point (1); the solver
                // checks the budget before each, so it overshoots by less than one step. The
                // exchange's largest indivisible piece is a sweep linearization, n (c + 1) with c
                // the cost of a dense sweep (docs/manifest.md#sweep), and it may add one more at
                // the result to state its certificate when the budget ended before a QP was
                // solved there (docs/solvers.md#sqp).
                let step = match objective {
                    SqpObjective::LeastSquares => n + 1,
                    SqpObjective::Minimax => 2 * n * (Evaluator::new(problem, 0).sweep_cost() + 1),
                    SqpObjective::RobustMinimax => unreachable!("not in the loop"),
                };
                assert!(
                    outcome.evaluations >= budget && outcome.evaluations < budget + step,
                    "{objective:?} n = {n}: {} for {budget}",
                    outcome.evaluations
                );
                let last = outcome.trace.last().expect("a trace");
                assert!(last.evaluations <= outcome.evaluations);
            }
        }
    }
}

#[test]
fn zero_budget_evaluates_nothing_but_run_reports_a_design() {
    let problem = paper_problem();
    let mut evaluator = Evaluator::new(&problem, 0);
    let output = sqp(SqpObjective::LeastSquares).solve(&mut evaluator, &mut rng(1), &[]);
    assert_eq!(evaluator.used(), 0);
    assert!(output.candidates.is_empty());
    let outcome = run(&sqp(SqpObjective::Minimax), &problem, 0, &mut rng(1));
    assert_eq!(
        outcome.evaluations, 1,
        "run evaluates the centre of the box"
    );
}

/// A change to the default settings.
type Change = Box<dyn Fn(&mut SqpSettings)>;

#[test]
fn settings_are_checked_at_their_edges() {
    let ok = SqpSettings::default();
    assert_eq!(ok.validate(), Ok(()));
    let with = |f: &dyn Fn(&mut SqpSettings)| {
        let mut s = SqpSettings::default();
        f(&mut s);
        s.validate()
    };
    let rejected: Vec<(&str, Change)> = vec![
        ("initial_radius", Box::new(|s| s.initial_radius = 0.0)),
        ("initial_radius", Box::new(|s| s.initial_radius = 0.51)),
        ("initial_radius", Box::new(|s| s.initial_radius = f64::NAN)),
        ("max_radius", Box::new(|s| s.max_radius = 0.0)),
        ("max_radius", Box::new(|s| s.max_radius = 1.01)),
        ("min_radius", Box::new(|s| s.min_radius = 0.0)),
        ("min_radius", Box::new(|s| s.min_radius = 0.1)),
        ("accept_ratio", Box::new(|s| s.accept_ratio = -1e-9)),
        ("accept_ratio", Box::new(|s| s.accept_ratio = 0.25)),
        ("poor_ratio", Box::new(|s| s.poor_ratio = 0.75)),
        ("good_ratio", Box::new(|s| s.good_ratio = 1.0)),
        ("grow", Box::new(|s| s.grow = 1.0)),
        ("grow", Box::new(|s| s.grow = f64::INFINITY)),
        ("shrink", Box::new(|s| s.shrink = 0.0)),
        ("shrink", Box::new(|s| s.shrink = 1.0)),
        ("margin", Box::new(|s| s.margin = -1e-12)),
        ("margin", Box::new(|s| s.margin = 0.51)),
        ("slack_penalty", Box::new(|s| s.slack_penalty = 0.0)),
        (
            "slack_penalty",
            Box::new(|s| s.slack_penalty = f64::INFINITY),
        ),
        ("tolerance", Box::new(|s| s.tolerance = -1e-12)),
        ("tolerance", Box::new(|s| s.tolerance = 1.0)),
        ("regularization", Box::new(|s| s.regularization = -1e-12)),
        ("abandon_radius", Box::new(|s| s.abandon_radius = -1e-12)),
        ("abandon_radius", Box::new(|s| s.abandon_radius = 0.11)),
        ("stall_radius", Box::new(|s| s.stall_radius = -1e-12)),
        ("stall_radius", Box::new(|s| s.stall_radius = 0.11)),
        (
            "abandon_progress",
            Box::new(|s| s.abandon_progress = -1e-12),
        ),
        ("abandon_progress", Box::new(|s| s.abandon_progress = 1.0)),
        (
            "abandon_progress",
            Box::new(|s| s.abandon_progress = f64::NAN),
        ),
        ("stall_progress", Box::new(|s| s.stall_progress = -1e-12)),
        ("stall_progress", Box::new(|s| s.stall_progress = 1.0)),
        ("abandon_margin", Box::new(|s| s.abandon_margin = -1e-12)),
        (
            "abandon_margin",
            Box::new(|s| s.abandon_margin = f64::INFINITY),
        ),
    ];
    for (field, change) in &rejected {
        let err = with(change.as_ref()).expect_err(field);
        assert!(err.starts_with(&format!("{field}:")), "{err}");
    }
    let accepted: Vec<Change> = vec![
        Box::new(|s| s.initial_radius = 0.5),
        Box::new(|s| s.max_radius = 1.0),
        Box::new(|s| s.min_radius = 0.099),
        Box::new(|s| s.accept_ratio = 0.0),
        Box::new(|s| s.margin = 0.0),
        Box::new(|s| s.margin = 0.5),
        Box::new(|s| s.tolerance = 0.0),
        Box::new(|s| s.regularization = 0.0),
        Box::new(|s| s.starts = 0),
        Box::new(|s| s.abandon_radius = 0.0),
        Box::new(|s| s.abandon_radius = 0.1),
        Box::new(|s| s.abandon_margin = 0.0),
        Box::new(|s| s.abandon_progress = 0.0),
        Box::new(|s| s.abandon_progress = 0.999),
        Box::new(|s| s.abandon_window = 0),
        Box::new(|s| s.stall_progress = 0.0),
        Box::new(|s| s.stall_radius = 0.0),
        Box::new(|s| s.stall_radius = 0.1),
    ];
    for change in &accepted {
        assert_eq!(with(change.as_ref()), Ok(()));
    }
    let parsed: SqpSettings =
        toml::from_str("objective = \"minimax\"\ninitial_radius = 0.2").expect("parses");
    assert_eq!(parsed.objective, SqpObjective::Minimax);
    assert_eq!(parsed.initial_radius, 0.2);
    assert!(toml::from_str::<SqpSettings>("radius = 0.2").is_err());
}

/// Measurements for the report (release, `--ignored --nocapture`): time per step, how many of 30
/// seeded runs (random starts, budget 1e5) reach the best F within 0.1 %, and the best minimax
/// max error.
#[test]
#[ignore]
fn measure_random_starts() {
    let problem = paper_problem();
    // Time per step: one local run from each of 30 seeded random starts.
    let ls = sqp(SqpObjective::LeastSquares);
    let mut steps = 0;
    let mut local_values = Vec::new();
    let t = Instant::now();
    for seed in 0..30 {
        let start = problem.random_point(&mut rng(seed));
        let mut evaluator = Evaluator::new(&problem, 100_000);
        let local = ls.refine(&mut evaluator, &start);
        steps += local.steps;
        local_values.push(local.value);
    }
    let elapsed = t.elapsed();
    println!(
        "single local runs: {steps} steps in {elapsed:?}, {:.1} us per step",
        elapsed.as_secs_f64() * 1e6 / steps as f64
    );
    for objective in [SqpObjective::LeastSquares, SqpObjective::Minimax] {
        let solver = sqp(objective);
        let t = Instant::now();
        let outcomes: Vec<Outcome> = (0..30)
            .map(|seed| run(&solver, &problem, 100_000, &mut rng(seed)))
            .collect();
        let elapsed = t.elapsed();
        let best = outcomes
            .iter()
            .map(|o| o.objective)
            .fold(f64::INFINITY, f64::min);
        let errors: Vec<f64> = outcomes
            .iter()
            .map(|o| metrics::evaluate(problem.objective(), &o.design, 401).max_err_deg)
            .collect();
        let within = outcomes
            .iter()
            .filter(|o| o.objective <= best * 1.001)
            .count();
        let best_err = errors.iter().copied().fold(f64::INFINITY, f64::min);
        let worst_err = errors.iter().copied().fold(0.0_f64, f64::max);
        let best_run = errors.iter().position(|&e| e == best_err).expect("30 runs");
        println!(
            "{objective:?}: 30 runs x 1e5 in {elapsed:?}; best F {best:e}; {within}/30 within 0.1 % of it; \
             max_err_deg best {best_err:.5} (design {:?}, F {:e}) worst {worst_err:.5}",
            outcomes[best_run].design, outcomes[best_run].objective
        );
        if objective == SqpObjective::LeastSquares {
            let local_within = local_values.iter().filter(|&&v| v <= best * 1.001).count();
            println!(
                "  single local runs from 30 random starts within 0.1 % of that best: {local_within}/30"
            );
        }
    }
}

/// With both turning directions in the objective, the minimax variant measures each right-turn
/// precision point in the outer (left) wheel as the metrics do, so it lowers the worse of the
/// left- and right-turn max errors below the least-squares design's.
#[test]
fn minimax_over_both_turns_lowers_the_worse_direction() {
    use steerbench::model::{Objective, ObjectiveSettings, Turns, Vehicle};
    let settings = ObjectiveSettings {
        turns: Turns::Both,
        ..ObjectiveSettings::default()
    };
    let objective = Objective::new(Vehicle::default(), &settings, Configuration::PAPER);
    let fixed = std::collections::BTreeMap::from([(4, 0.0)]);
    let problem = Problem::new(objective, &LOWER, &UPPER, &fixed);
    let worse = |outcome: &Outcome| {
        let m = metrics::evaluate(problem.objective(), &outcome.design, 401);
        assert_eq!(m.status, metrics::Status::Ok);
        m.max_err_deg.max(m.max_err_right_deg)
    };
    let least_squares = run(
        &sqp(SqpObjective::LeastSquares),
        &problem,
        20_000,
        &mut rng(3),
    );
    let minimax = run(&sqp(SqpObjective::Minimax), &problem, 20_000, &mut rng(3));
    let (ls, mm) = (worse(&least_squares), worse(&minimax));
    assert!(mm < ls - 0.005, "minimax {mm} vs least squares {ls}");
}

/// The closed-form least-squares step (an active-set Cholesky solve with its KKT conditions
/// checked) is the QP's solution: on seeded random points and trust-region radii where it
/// applies, clarabel's step has the same QP objective within clarabel's gap tolerance (1e-8,
/// so within 1e-7 here), never a lower one, and the same step as far as the objective's curvature
/// pins it (`1/2 du' H du <= dq`; the steps differ only along directions the model barely sees). The objective is recomputed here from the
/// linearization: `q(u) = (|r_A + J_A S u|^2 - |r_A|^2) / F + mu/2 |u|^2` (module docs).
#[test]
fn closed_form_step_agrees_with_the_qp() {
    use nalgebra::{DMatrix, DVector};
    use steerbench::solve::sqp::{LeastSquaresStep, StepMethod, StepPath};
    let problem = paper_problem();
    let solver = sqp(SqpObjective::LeastSquares);
    let mu = solver.settings.regularization;
    let ranges: Vec<f64> = UPPER.iter().zip(&LOWER).map(|(h, l)| h - l).collect();
    let mut generator = rng(11);
    let mut agreed = 0;
    for trial in 0..200 {
        let random = problem.random_point(&mut generator);
        let z: Vec<f64> = if trial % 2 == 0 {
            random
        } else {
            // Near the published optimum, where the bounds bind.
            PUBLIC_DESIGN
                .iter()
                .zip(&random)
                .map(|(p, r)| p + 0.01 * (r - p))
                .collect()
        };
        let radius = [0.3, 0.1, 0.01, 1e-3][trial % 4];
        let mut evaluator = Evaluator::new(&problem, 100);
        let lin = evaluator.linearize(&z);
        let Some(LeastSquaresStep {
            u: closed,
            path: StepPath::ClosedForm,
            ..
        }) = solver.least_squares_step(&problem, &z, &lin, radius, StepMethod::Fastest, &[])
        else {
            continue;
        };
        let reference = solver
            .least_squares_step(&problem, &z, &lin, radius, StepMethod::QpEveryRow, &[])
            .expect("clarabel solves it");
        assert_eq!(reference.path, StepPath::Qp);
        let qp = reference.u;
        let js = DMatrix::from_fn(21, 6, |k, j| lin.linearization.jacobian[(k, j)] * ranges[j]);
        let r = lin.linearization.residuals.rows(0, 21).into_owned();
        let q = |u: &[f64]| {
            let u = DVector::from_column_slice(u);
            ((&r + &js * &u).norm_squared() - r.norm_squared()) / lin.objective
                + 0.5 * mu * u.norm_squared()
        };
        let (q_closed, q_qp) = (q(&closed), q(&qp));
        assert!(
            q_closed <= q_qp + 1e-9 && q_qp - q_closed <= 1e-7 + 1e-6 * q_closed.abs(),
            "trial {trial}: q {q_closed:e} (closed form) vs {q_qp:e} (QP)"
        );
        let hessian = js.transpose() * &js * (2.0 / lin.objective) + DMatrix::identity(6, 6) * mu;
        // u* minimizes the convex q over the feasible set, so q(u) - q(u*) >= 1/2 du' H du.
        let du = DVector::from_iterator(6, qp.iter().zip(&closed).map(|(a, b)| a - b));
        let curvature = 0.5 * du.dot(&(&hessian * &du));
        assert!(
            curvature <= (q_qp - q_closed).max(0.0) + 1e-9,
            "trial {trial}: closed form {closed:?} vs QP {qp:?}"
        );
        agreed += 1;
    }
    assert!(agreed >= 50, "only {agreed} closed-form steps");
}

/// `stall_radius` only cuts QPs that do not move the iterate: on `experiments/transmission.toml`'s
/// problem, configuration (1, -1, -1), local runs from seeded random starts end where the same
/// runs without it (`stall_radius = 0`, shrinking down to `min_radius`) end, within 1e-6 of `F`,
/// and solve fewer QPs in all.
#[test]
fn stall_radius_saves_qps_without_moving_the_result() {
    let configuration = Configuration::new([1, -1, -1]).expect("signs");
    let problem = symmetric_problem(configuration, Some(35.0));
    let stalling = sqp(SqpObjective::LeastSquares);
    let shrinking = Sqp {
        settings: SqpSettings {
            stall_radius: 0.0,
            ..SqpSettings::default()
        },
    };
    let (mut steps_stalling, mut steps_shrinking) = (0, 0);
    for seed in 0..12 {
        let start = problem.random_point(&mut rng(seed));
        let a = stalling.refine(&mut Evaluator::new(&problem, 5_000), &start);
        let b = shrinking.refine(&mut Evaluator::new(&problem, 5_000), &start);
        assert!(
            (a.value - b.value).abs() <= 1e-6 * b.value.abs(),
            "seed {seed}: F {} (stall_radius) vs {} (none)",
            a.value,
            b.value
        );
        steps_stalling += a.steps;
        steps_shrinking += b.steps;
    }
    assert!(
        steps_stalling < steps_shrinking,
        "{steps_stalling} QPs with stall_radius, {steps_shrinking} without"
    );
    println!("{steps_stalling} QPs with stall_radius, {steps_shrinking} without");
}

/// `abandon_window` stops local runs that crawl far above the best, and only those: on the paper's
/// problem in configuration (1, -1, 1), where about one local run in 100 crawls along the assembly
/// boundary for thousands of steps, local runs from 100 seeded random starts, each after the evaluator has met a good design (F = 9.0e-4, an
/// `sqp` optimum of this configuration), are run with the window and without it
/// (`abandon_window = 0`). One or more are abandoned (not converged, budget left, after at least
/// a window of steps); every abandoned run was, without the window, still more than 1 % above the best when it
/// ended (the window cost nothing on these starts); and the window saves most of the steps.
#[test]
fn abandon_window_stops_only_runs_that_crawl_far_above_the_best() {
    let configuration = Configuration::new([1, -1, 1]).expect("signs");
    let problem = Problem::new(
        paper_objective(configuration),
        &LOWER,
        &UPPER,
        &BTreeMap::new(),
    );
    let good = run(
        &sqp(SqpObjective::LeastSquares),
        &problem,
        20_000,
        &mut rng(1),
    );
    let good_z = problem.free_part(&good.design);
    let windowed = sqp(SqpObjective::LeastSquares);
    let unwindowed = Sqp {
        settings: SqpSettings {
            abandon_window: 0,
            ..SqpSettings::default()
        },
    };
    let (mut abandoned, mut steps_windowed, mut steps_unwindowed) = (0, 0, 0);
    for seed in 100..200 {
        let start = problem.random_point(&mut rng(seed));
        let local = |solver: &Sqp| {
            let mut evaluator = Evaluator::new(&problem, 100_000);
            let best = evaluator.value(&good_z);
            let local = solver.refine(&mut evaluator, &start);
            let exhausted = evaluator.exhausted();
            (local, best, exhausted)
        };
        let (a, best, a_exhausted) = local(&windowed);
        let (b, _, _) = local(&unwindowed);
        assert!(best < 9.1e-4, "the good design's F is {best}");
        steps_windowed += a.steps;
        steps_unwindowed += b.steps;
        if !a.converged && !a_exhausted && a.steps < b.steps {
            abandoned += 1;
            assert!(
                a.steps >= 50,
                "seed {seed}: abandoned after {} steps",
                a.steps
            );
            assert!(
                a.value > best * 1.01 && b.value > best * 1.01,
                "seed {seed}: abandoned at F {} though the run ends at {} (best {best})",
                a.value,
                b.value
            );
        }
    }
    assert!(abandoned >= 1, "no run abandoned");
    assert!(
        2 * steps_windowed < steps_unwindowed,
        "{steps_windowed} steps with the window, {steps_unwindowed} without"
    );
    println!(
        "{abandoned} abandoned; {steps_windowed} steps with the window, {steps_unwindowed} without"
    );
}

/// `stall_progress` restarts a local run that stalls while it holds the best `F`: in the
/// committed `symmetric` experiment (e = 0, both turns), configuration (-1, 1, -1), replicate 18
/// (its seed below), the first local run crawled at a trust-region radius of about 1e-7 for the
/// whole budget and the run reported F = 5.39 (unassembled), where every other replicate found
/// F = 0.0144166. With the setting the same seed finds that optimum; without it
/// (`stall_progress = 0`) the run still stalls.
#[test]
fn stall_progress_restarts_a_run_that_stalls_holding_the_best() {
    let problem = symmetric_problem(Configuration::new([-1, 1, -1]).expect("signs"), None);
    let seed = 9_511_522_374_424_269_571;
    let restarting = run(
        &sqp(SqpObjective::LeastSquares),
        &problem,
        100_000,
        &mut rng(seed),
    );
    let stalling = run(
        &Sqp {
            settings: SqpSettings {
                stall_progress: 0.0,
                ..SqpSettings::default()
            },
        },
        &problem,
        100_000,
        &mut rng(seed),
    );
    assert!(
        (restarting.objective - 0.014416466).abs() < 1e-8,
        "F = {} with stall_progress",
        restarting.objective
    );
    assert!(
        stalling.objective > 5.0,
        "F = {} without stall_progress: the run no longer stalls, so this test shows nothing",
        stalling.objective
    );
}
