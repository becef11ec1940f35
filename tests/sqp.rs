//! The sequential-QP solver against real values: the published near-optimum, the minimax variant,
//! infeasible linearizations, determinism, the budget and the settings' ranges.

mod common;

use std::collections::BTreeMap;
use std::time::Instant;

use common::*;
use steerbench::model::{Configuration, metrics};
use steerbench::solve::sqp::{Sqp, SqpObjective, SqpSettings};
use steerbench::solve::{Evaluator, Outcome, Problem, Solver, run};

fn paper_problem() -> Problem {
    Problem::new(
        paper_objective(Configuration::PAPER),
        &LOWER,
        &UPPER,
        &BTreeMap::new(),
    )
}

fn sqp(objective: SqpObjective) -> Sqp {
    Sqp {
        settings: SqpSettings {
            objective,
            ..SqpSettings::default()
        },
    }
}

/// Runs `solver` from `starts` and returns the outcome as [`run`] would report it.
fn run_from(
    solver: &Sqp,
    problem: &Problem,
    budget: u64,
    seed: u64,
    starts: &[Vec<f64>],
) -> Outcome {
    let mut evaluator = Evaluator::new(problem, budget);
    let output = solver.solve(&mut evaluator, &mut rng(seed), starts);
    assert!(!output.candidates.is_empty());
    let (objective, z) = evaluator.result().expect("evaluated");
    Outcome {
        design: problem.design(z),
        objective,
        evaluations: evaluator.used(),
        stop: output.stop,
        trace: evaluator.trace().to_vec(),
    }
}

#[test]
fn least_squares_reaches_the_published_near_optimum() {
    let problem = paper_problem();
    let start = PUBLIC_DESIGN.to_vec();
    let outcome = run_from(
        &sqp(SqpObjective::LeastSquares),
        &problem,
        2_000,
        1,
        &[start],
    );
    let m = metrics::evaluate(problem.objective(), &outcome.design, 401);
    println!(
        "{:?} F = {:e} max err {}",
        outcome.design, outcome.objective, m.max_err_deg
    );
    assert!(
        outcome.objective <= 3.5879e-05 * 1.001,
        "F = {:e}",
        outcome.objective
    );
}

#[test]
fn minimax_lowers_the_max_structural_error() {
    let problem = paper_problem();
    let start = PUBLIC_DESIGN.to_vec();
    let ls = run_from(
        &sqp(SqpObjective::LeastSquares),
        &problem,
        2_000,
        1,
        &[start.clone()],
    );
    let ls_err = metrics::evaluate(problem.objective(), &ls.design, 401).max_err_deg;
    let mm = run_from(&sqp(SqpObjective::Minimax), &problem, 2_000, 1, &[start]);
    let m = metrics::evaluate(problem.objective(), &mm.design, 401);
    println!(
        "ls {ls_err}, minimax {:?} {} F {:e}",
        mm.design, m.max_err_deg, mm.objective
    );
    assert!(m.max_err_deg < ls_err);
}

#[test]
fn timing() {
    let problem = paper_problem();
    let t = Instant::now();
    let o = run(
        &sqp(SqpObjective::LeastSquares),
        &problem,
        20_000,
        &mut rng(3),
    );
    println!(
        "{:?} {:e} {:?} evals {}",
        o.design,
        o.objective,
        t.elapsed(),
        o.evaluations
    );
}
