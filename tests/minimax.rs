//! The minimax objective over the dense sweep (docs/objective.md#minimax-over-the-dense-sweep, issue 8): the exchange method against an
//! independently located optimum, constraints restored from a start where the penalty acts, a
//! transmission floor met on the sweep, honest costs, and the chain rule on every configuration.

mod common;

use std::collections::BTreeMap;
use std::sync::Mutex;

use common::*;
use rand_chacha::ChaCha8Rng;
use steerbench::model::sweep_error::dense_sweep;
use steerbench::model::{Configuration, Design, metrics};
use steerbench::solve::chain::Chain;
use steerbench::solve::ga::{Ga, GaSettings};
use steerbench::solve::sqp::{Sqp, SqpObjective, SqpSettings};
use steerbench::solve::{Evaluator, ObjectiveKind, Problem, Solver, SolverOutput, run};

fn sqp(objective: SqpObjective) -> Sqp {
    Sqp {
        settings: SqpSettings {
            objective,
            ..SqpSettings::default()
        },
    }
}

/// The dense-sweep objective of docs/objective.md#minimax-over-the-dense-sweep at a design: `Some(max |eps|)` among designs that meet
/// every constraint at every sweep point and every precision point, else `None`.
fn minimax_objective(problem: &Problem, x: &Design) -> Option<f64> {
    let sweep = dense_sweep(problem.objective(), x);
    let precision = problem.objective().breakdown(x).penalty;
    (sweep.feasible() && precision == 0.0).then_some(sweep.max_abs_deg)
}

/// Golden-section search of a unimodal function on `[lo, hi]` to `tol`.
fn golden(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64, tol: f64) -> f64 {
    let r = (5.0_f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (hi - r * (hi - lo), lo + r * (hi - lo));
    let (mut fa, mut fb) = (f(a), f(b));
    while hi - lo > tol {
        if fa < fb {
            hi = b;
            b = a;
            fb = fa;
            a = hi - r * (hi - lo);
            fa = f(a);
        } else {
            lo = a;
            a = b;
            fa = fb;
            b = lo + r * (hi - lo);
            fb = f(b);
        }
    }
    0.5 * (lo + hi)
}

/// With only `beta` free (the other five at the public design), the minimax optimum over the dense
/// sweep is where two extrema of opposite sign are equal (`n_free + 1 = 2`). Located
/// independently by golden section on the metrics' max error, the exchange method must reach it
/// and say that two extrema are active with a gap near zero.
#[test]
fn exchange_reaches_an_equioscillating_one_variable_optimum() {
    let objective = paper_objective(Configuration::PAPER);
    let fixed: BTreeMap<usize, f64> = (0..5).map(|i| (i, PUBLIC_DESIGN[i])).collect();
    let mut lower = LOWER;
    let mut upper = UPPER;
    lower[5] = PUBLIC_DESIGN[5] - 2.0;
    upper[5] = PUBLIC_DESIGN[5] + 2.0;
    let problem = Problem::new(objective.clone(), &lower, &upper, &fixed);
    let error = |beta: f64| {
        let mut x = PUBLIC_DESIGN;
        x[5] = beta;
        metrics::evaluate(&objective, &x, 401).max_err_deg
    };
    let beta = golden(error, lower[5], upper[5], 1e-10);
    let reference = error(beta);
    let outcome = run(&sqp(SqpObjective::Minimax), &problem, 3_000, &mut rng(1));
    let got = metrics::evaluate(&objective, &outcome.design, 401);
    assert!(
        (got.max_err_deg - reference).abs() <= 1e-6 * reference,
        "exchange {} at beta {}, golden section {reference} at {beta}",
        got.max_err_deg,
        outcome.design[5]
    );
    let certificate = outcome
        .certificate
        .expect("a minimax run certifies its result");
    assert_eq!(certificate.active_extrema, 2, "{certificate:?}");
    assert!(certificate.gap_deg.abs() <= 1e-6, "{certificate:?}");
    // The two active extrema have opposite signs.
    let sweep = dense_sweep(&objective, &outcome.design);
    let top: Vec<f64> = sweep
        .samples
        .iter()
        .map(|s| s.error_deg)
        .filter(|e| e.abs() >= (1.0 - 1e-3) * sweep.max_abs_deg)
        .collect();
    assert!(top.iter().any(|&e| e > 0.0) && top.iter().any(|&e| e < 0.0));
}

/// Issue 8's failure: in `results/transmission/`, (1, -1, -1), `ga+sqp` ended a hair outside the
/// floor (penalty 1.25e-8 at the precision points; 32.6 degrees on the right-turn sweep), the old
/// minimax rejected that start and restarted from random points (30.47 degrees). Now it is
/// restored: the result meets the floor on the whole sweep, both turns, near the start's error.
#[test]
fn minimax_restores_a_start_where_the_transmission_penalty_acts() {
    let floor = 35.0;
    let problem = symmetric_problem(Configuration::new([1, -1, -1]).unwrap(), Some(floor));
    let start: Design = [
        8.000000000336133,
        41.27944718127713,
        10.762076155469577,
        5.000000000161239,
        0.0,
        269.9720124986753,
        0.0,
        0.0,
    ];
    let start_sweep = dense_sweep(problem.objective(), &start);
    assert!(
        start_sweep.penalty > 0.0 && problem.objective().breakdown(&start).penalty > 0.0,
        "the start violates the floor"
    );
    let mut evaluator = Evaluator::new(&problem, 10_000);
    sqp(SqpObjective::Minimax).solve(&mut evaluator, &mut rng(4), &[problem.free_part(&start)]);
    let (_, z) = evaluator.result().expect("evaluated");
    let x = problem.design(z);
    let sweep = dense_sweep(problem.objective(), &x);
    assert!(minimax_objective(&problem, &x).is_some(), "{sweep:?}");
    let m = metrics::evaluate(problem.objective(), &x, 401);
    assert_eq!(m.status, metrics::Status::Ok);
    assert!(!m.right_locks);
    assert!(m.min_transmission_deg >= floor - 1e-9, "{m:?}");
    assert!(m.min_transmission_right_deg >= floor - 1e-9, "{m:?}");
    println!(
        "start {} (infeasible), minimax {} feasible",
        start_sweep.max_abs_deg, sweep.max_abs_deg
    );
    assert!(
        sweep.max_abs_deg <= start_sweep.max_abs_deg + 0.5,
        "minimax {} vs its start {}",
        sweep.max_abs_deg,
        start_sweep.max_abs_deg
    );
}

/// A dense sweep costs ceil(m / n) evaluations and its linearization n_free times that.
#[test]
fn a_dense_sweep_costs_ceil_m_over_n_evaluations() {
    let left = paper_problem();
    let mut evaluator = Evaluator::new(&left, 1_000);
    assert_eq!(evaluator.sweep_cost(), 20); // ceil(401 / 21)
    let z = left.free_part(&PUBLIC_DESIGN);
    let sweep = evaluator.dense_sweep(&z);
    assert_eq!(evaluator.used(), 20);
    evaluator.linearize_sweep(&z, &sweep);
    // n_free dense sweeps and n_free for the precision points' constraint rows.
    assert_eq!(evaluator.used(), 20 + 6 * (20 + 1));
    let both = symmetric_problem(Configuration::PAPER, None);
    let evaluator = Evaluator::new(&both, 1_000);
    assert_eq!(evaluator.sweep_cost(), 20); // ceil(802 / 41)
}

/// A stage that records the run's result (by its own objective) after it ran.
struct Recording {
    inner: Box<dyn Solver + Send + Sync>,
    results: std::sync::Arc<Mutex<Vec<Vec<f64>>>>,
}

impl Solver for Recording {
    fn solve(
        &self,
        evaluator: &mut Evaluator<'_>,
        rng: &mut ChaCha8Rng,
        starts: &[Vec<f64>],
    ) -> SolverOutput {
        let output = self.inner.solve(evaluator, rng, starts);
        if let Some((_, z)) = evaluator.result() {
            self.results.lock().unwrap().push(z.to_vec());
        }
        output
    }

    fn objective_kind(&self) -> ObjectiveKind {
        self.inner.objective_kind()
    }
}

/// A chain reports the best design any stage found, judged by its last stage's objective
/// (docs/model.md#transmission-joints): on every configuration, with and without a transmission floor, `ga -> sqp ->
/// minimax` reports a design no worse on the dense-sweep objective than any stage's result, and
/// `ga -> sqp` one whose `F` is no worse than any stage's.
#[test]
fn a_chain_never_reports_worse_than_any_stage_by_its_last_stage_objective() {
    let ga = || {
        Box::new(Ga {
            settings: GaSettings::default(),
        }) as Box<dyn Solver + Send + Sync>
    };
    let mut feasible_runs = 0;
    for floor in [None, Some(35.0)] {
        for t in Configuration::all() {
            let problem = symmetric_problem(t, floor);
            for minimax_last in [true, false] {
                let results = std::sync::Arc::new(Mutex::new(Vec::new()));
                let record = |inner: Box<dyn Solver + Send + Sync>| {
                    Box::new(Recording {
                        inner,
                        results: results.clone(),
                    }) as Box<dyn Solver + Send + Sync>
                };
                let mut stages = vec![
                    (record(ga()), 0.7),
                    (record(Box::new(sqp(SqpObjective::LeastSquares))), 0.2),
                ];
                if minimax_last {
                    stages.push((record(Box::new(sqp(SqpObjective::Minimax))), 0.1));
                } else {
                    stages[1].1 = 0.3;
                }
                let chain = Chain { stages };
                let outcome = run(&chain, &problem, 8_000, &mut rng(11));
                let stage_results = results.lock().unwrap().clone();
                let label = format!("{t:?} floor {floor:?} minimax {minimax_last}");
                if minimax_last {
                    assert_eq!(chain.objective_kind(), ObjectiveKind::Minimax);
                    let reported = minimax_objective(&problem, &outcome.design);
                    for z in &stage_results {
                        let stage = minimax_objective(&problem, &problem.design(z));
                        if let Some(stage) = stage {
                            let reported = reported.unwrap_or_else(|| {
                                panic!("{label}: a stage met the constraints, the chain did not")
                            });
                            assert!(
                                reported <= stage,
                                "{label}: chain {reported} > stage {stage}"
                            );
                        }
                    }
                    feasible_runs += usize::from(reported.is_some());
                } else {
                    assert_eq!(chain.objective_kind(), ObjectiveKind::LeastSquares);
                    for z in &stage_results {
                        let stage = problem.objective().value(&problem.design(z));
                        assert!(outcome.objective <= stage, "{label}");
                    }
                }
            }
        }
    }
    // The invariant is not vacuous: most configurations have a design that meets the constraints.
    assert!(feasible_runs >= 8, "{feasible_runs}");
}

/// The committed `results/paper/` (-1, 1, -1) `ga+sqp+minimax` result of the linear exchange
/// (replicate 0 at 740bee0: 0.440359444 deg, gap 1.2e-4 deg after its whole share) lies on the
/// floor of a valley of `M`: fewer active extrema than the `n_free + 1 = 7` that would fix it.
/// The linear exchange crawled along it at a region of 3.9e-4; with the Lagrangian's Hessian
/// model and the second-order correction (docs/solvers.md#sqp) the exchange must reach the
/// valley's stationary point from there, certified (gap within 1e-6 deg of zero), at the
/// 0.44034008 deg that 10 of 10 seeds of the whole chain reached from their own GA runs.
#[test]
fn the_exchange_reaches_a_stationary_point_along_a_valley_of_the_maximum() {
    let t = Configuration::new([-1, 1, -1]).unwrap();
    let problem = Problem::new(
        paper_objective(t),
        &LOWER,
        &UPPER,
        &std::collections::BTreeMap::new(),
    );
    let start: Design = [
        15.46762992679626,
        49.999999966263786,
        18.781019307886385,
        5.000000030683539,
        1.6742379398168534,
        267.7748630196738,
        0.0,
        0.0,
    ];
    let start_error = dense_sweep(problem.objective(), &start).max_abs_deg;
    assert!((start_error - 0.4403594435).abs() <= 1e-9, "{start_error}");
    let mut evaluator = Evaluator::new(&problem, 10_000);
    sqp(SqpObjective::Minimax).solve(&mut evaluator, &mut rng(1), &[problem.free_part(&start)]);
    let (_, z) = evaluator.result().expect("evaluated");
    let x = problem.design(z);
    let error = minimax_objective(&problem, &x).expect("feasible");
    let certificate = evaluator
        .certificate()
        .expect("a minimax run certifies its result");
    println!(
        "start {start_error}, exchange {error}, {certificate:?}, {} evaluations",
        evaluator.used()
    );
    assert!(certificate.gap_deg.abs() <= 1e-6, "{certificate:?}");
    assert!(error <= 0.4403401, "{error} from {start_error}");
}

/// The minimax exchange on an aligned problem, both turns, under the 35 deg floor, from a
/// committed result: `signs` its configuration, `variables` the start in the mechanism's
/// variables, `start_error` that start's committed `max_err_deg` (checked, to 1e-9), with
/// `budget` evaluations. Returns the result's dense-sweep error, its certificate and the start's
/// error.
fn aligned_exchange_under_the_floor(
    name: &str,
    signs: &[i64],
    fixed: impl Fn(&[f64], &[f64]) -> BTreeMap<usize, f64>,
    variables: &[f64],
    start_error: f64,
    budget: u64,
) -> (f64, steerbench::solve::Certificate) {
    use steerbench::model::{Alignment, Mechanism, Objective, ObjectiveSettings, Turns, Vehicle};
    let mechanism = Mechanism::named(name);
    let objective = Objective::new(
        Vehicle::default(),
        &ObjectiveSettings {
            turns: Turns::Both,
            min_transmission_deg: Some(35.0),
            alignment: Alignment::Toe,
            ..ObjectiveSettings::default()
        },
        Configuration::of(mechanism, signs).unwrap(),
    );
    let (lower, upper) = mechanism.default_bounds();
    let problem = Problem::new(objective, &lower, &upper, &fixed(&lower, &upper));
    let start = mechanism.design_of(variables);
    let error = dense_sweep(problem.objective(), &start).max_abs_deg;
    assert!((error - start_error).abs() <= 1e-9, "{error}");
    let mut evaluator = Evaluator::new(&problem, budget);
    sqp(SqpObjective::Minimax).solve(&mut evaluator, &mut rng(1), &[problem.free_part(&start)]);
    let (_, z) = evaluator.result().expect("evaluated");
    let x = problem.design(z);
    let error = minimax_objective(&problem, &x).expect("feasible");
    let certificate = evaluator.certificate().expect("a minimax run certifies");
    println!("start {start_error}, exchange {error}, {certificate:?}");
    (error, certificate)
}

/// The aligned four-bar (-1) under the 35 deg floor, both turns (`results/mechanisms-aligned`,
/// `de+sqp+minimax` replicate 0 at 6977908: 3.1202558 deg, gap -1.63e-4 deg, like 21 other runs
/// there). The QP divided its rows by the six-bar's `b^2, d^2, b^2` in turn, three rows per pose:
/// the four-bar has one, so a third of its assembly rows and of its floor rows were divided by
/// `d^2 = 0` (clamped to 1e-12) and clarabel's solution stood off `u = 0` at a feasible point. With
/// each mechanism's own row scales ([`MechanismSpec::row_scales`]) the exchange certifies from
/// there within a few thousand evaluations (it did not: -1.64e-4 deg).
#[test]
fn the_aligned_four_bar_under_the_floor_certifies_from_a_committed_result() {
    let start_error = 3.120255838427198;
    let (error, certificate) = aligned_exchange_under_the_floor(
        "four_bar",
        &[-1],
        // The runner's problem: `b` solved by alignment, held at the middle of its bounds.
        |lower, upper| BTreeMap::from([(1, 0.5 * (lower[1] + upper[1]))]),
        &[8.00078226459013, 72.43321842587406, 257.12045810273895],
        start_error,
        3_000,
    );
    assert!(certificate.gap_deg.abs() <= 1e-6, "{certificate:?}");
    assert!(error <= start_error, "{error} from {start_error}");
}

/// The committed `mechanisms-aligned` (128d0f4) ended the GA chain's exchange on the aligned
/// six-bar (1, -1, -1) under the 35 deg floor uncertified in 27 of 30 seeds, replicate 1 at
/// 3.5715578 deg with a gap of 0.0455 deg: along the active floor and the rod's reach each step
/// left the rows at second order, by some 1e-6, which the merit prices at the step's gain, and
/// the region stayed at 1e-3. With the rows in the second-order correction the exchange from
/// there reaches 3.53490 deg within the stage's 1e4 evaluations, certified (without them:
/// 3.55853 deg, where a slower descent happened to stop).
#[test]
fn the_aligned_six_bar_along_its_floor_and_reach_certifies_from_a_committed_result() {
    let start_error = 3.571557764672093;
    let (error, certificate) = aligned_exchange_under_the_floor(
        "six_bar",
        &[1, -1, -1],
        |_, _| BTreeMap::new(),
        &[
            8.000000001653829,
            33.088033416932284,
            12.476116555021758,
            5.442069268252654,
            -4.842510137594494,
            270.64596135428104,
        ],
        start_error,
        10_000,
    );
    assert!(certificate.gap_deg.abs() <= 1e-4, "{certificate:?}");
    assert!(error <= start_error - 0.03, "{error} from {start_error}");
}

/// The unaligned six-bar (-1, 1, -1), both turns, no floor (`results/mechanisms`): the run at
/// 128d0f4 ended every seed certified at 1.30195 deg, the run at eb825f3 at 1.30234 (the best
/// replicates 19 and 25 below). From either design the exchange stays, certified: both are
/// stationary points of the sweep's maximum (`b` and `d` on their bounds, the right turn's lock
/// row binding), and which one a run reaches is its path, not a failure to converge.
#[test]
fn the_six_bar_minus_plus_minus_has_two_stationary_points_near_its_lock() {
    use steerbench::model::{Mechanism, Objective, ObjectiveSettings, Turns, Vehicle};
    let mechanism = Mechanism::named("six_bar");
    let objective = Objective::new(
        Vehicle::default(),
        &ObjectiveSettings {
            turns: Turns::Both,
            ..ObjectiveSettings::default()
        },
        Configuration::of(mechanism, &[-1, 1, -1]).unwrap(),
    );
    let (lower, upper) = mechanism.default_bounds();
    let problem = Problem::new(objective, &lower, &upper, &BTreeMap::new());
    let committed = [
        (
            [
                9.47456361495883,
                49.9999999988543,
                13.54792866319859,
                5.000000000445266,
                2.3583847703888e-11,
                263.34371920121964,
            ],
            1.3019364427669302,
        ),
        (
            [
                9.48813432340498,
                49.9999999999146,
                13.562387198351791,
                5.000000000056042,
                3.437122535458107e-12,
                263.34894434935455,
            ],
            1.3023382385561035,
        ),
    ];
    for (variables, committed_error) in committed {
        let start = mechanism.design_of(&variables);
        let start_error = dense_sweep(problem.objective(), &start).max_abs_deg;
        assert!(
            (start_error - committed_error).abs() <= 1e-9,
            "{start_error}"
        );
        let mut evaluator = Evaluator::new(&problem, 10_000);
        sqp(SqpObjective::Minimax).solve(&mut evaluator, &mut rng(1), &[problem.free_part(&start)]);
        let (_, z) = evaluator.result().expect("evaluated");
        let error = minimax_objective(&problem, &problem.design(z)).expect("feasible");
        let certificate = evaluator.certificate().expect("a minimax run certifies");
        println!("start {start_error}, exchange {error}, {certificate:?}");
        assert!(certificate.gap_deg.abs() <= 1e-4, "{certificate:?}");
        assert!(
            (error - start_error).abs() <= 1e-6,
            "{error} from {start_error}"
        );
    }
}
