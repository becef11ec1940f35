//! Random search: every point drawn uniformly in the bounds from the run's generator, in order,
//! the best one reported; the solver contract (reproducible, exact budgets) and starts first.

mod common;

use std::path::Path;

use common::*;
use steerbench::experiment::manifest;
use steerbench::solve::random_search::RandomSearch;
use steerbench::solve::{Evaluator, Solver, run};

#[test]
fn a_run_is_the_best_of_its_uniform_draws() {
    // The same generator drawn by hand: Problem::random_point N times, the minimum of F.
    let problem = paper_problem();
    let budget = 2_000;
    let outcome = run(&RandomSearch::default(), &problem, budget, &mut rng(21));
    let mut by_hand = rng(21);
    let mut best = f64::INFINITY;
    let mut improvements = Vec::new();
    for i in 1..=budget {
        let z = problem.random_point(&mut by_hand);
        let value = problem.objective().value(&problem.design(&z));
        if value < best {
            best = value;
            improvements.push((i, value));
        }
    }
    assert_eq!(outcome.objective.to_bits(), best.to_bits());
    let trace: Vec<(u64, f64)> = outcome
        .trace
        .iter()
        .map(|p| (p.evaluations, p.objective))
        .collect();
    assert_eq!(trace, improvements);
}

#[test]
fn draws_are_uniform_in_the_bounds() {
    // Problem::random_point, the only source of random search's points: each coordinate's mean
    // and variance within 4 standard errors of the uniform law's (l + h) / 2 and (h - l)^2 / 12.
    let problem = paper_problem();
    let mut rng = rng(5);
    let n = 20_000;
    let points: Vec<Vec<f64>> = (0..n).map(|_| problem.random_point(&mut rng)).collect();
    for j in 0..problem.dimension() {
        let (lo, hi) = (problem.lower()[j], problem.upper()[j]);
        let mean = points.iter().map(|p| p[j]).sum::<f64>() / n as f64;
        let var = points.iter().map(|p| (p[j] - mean).powi(2)).sum::<f64>() / n as f64;
        let sd = (hi - lo) / 12f64.sqrt();
        assert!(
            (mean - 0.5 * (lo + hi)).abs() < 4.0 * sd / (n as f64).sqrt(),
            "{j}: {mean}"
        );
        assert!((var / (sd * sd) - 1.0).abs() < 0.03, "{j}: {var}");
        assert!(points.iter().all(|p| p[j] >= lo && p[j] <= hi));
    }
}

#[test]
fn same_seed_gives_the_same_run_and_another_seed_another_design() {
    assert_reproducible(&RandomSearch::default(), 3_000);
}

#[test]
fn budget_is_met_exactly_and_reported_exactly() {
    for output in assert_exact_budgets(&RandomSearch::default(), &[1, 7, 8, 1_013], 5) {
        assert!(!output.candidates.is_empty() && output.candidates.len() <= 8);
    }
}

#[test]
fn starts_are_evaluated_first() {
    let problem = paper_problem();
    let start = problem.free_part(&PUBLIC_DESIGN);
    let mut outside = start.clone();
    outside[4] = 14.0; // clamped to 13: the public design
    let mut evaluator = Evaluator::new(&problem, 500);
    RandomSearch::default().solve(&mut evaluator, &mut rng(0), &[outside]);
    let (best, z) = evaluator.best().unwrap();
    assert_eq!(z, start.as_slice());
    assert_eq!(evaluator.trace()[0].evaluations, 1);
    assert!((best - 3.5879e-05).abs() < 1e-8, "{best}");
}

#[test]
fn manifest_reads_random_search_and_refuses_settings() {
    let text = "name = \"m\"\n[[solver]]\nkind = \"random_search\"\n";
    let m = manifest::parse(Path::new("m.toml"), text).unwrap();
    assert_eq!(m.solvers[0].kind_name(), "random_search");
    let bad = "name = \"m\"\n[[solver]]\nkind = \"random_search\"\nsamples = 3\n";
    let err = manifest::parse(Path::new("m.toml"), bad).unwrap_err();
    assert_eq!(err.field.as_deref(), Some("solver[0].samples"), "{err}");
}
