//! The exact anytime data of `anytime.csv` against a brute-force per-evaluation log: a solver that
//! writes down every value it evaluates, so the first evaluation at which the running minimum of
//! `F` reaches each target, and the best design within each budget, can be read off directly.

mod common;

use std::cell::RefCell;
use std::collections::BTreeMap;

use rand_chacha::ChaCha8Rng;
use steerbench::experiment::anytime::{self, FIXED_BUDGETS, K_MIN, TARGETS_PER_DECADE};
use steerbench::model::{Configuration, Design, metrics};
use steerbench::solve::{self, Evaluator, Problem, Solver, SolverOutput, StopReason};

/// Random search that logs every evaluation (value and design) in the order made.
struct LoggingSearch {
    log: RefCell<Vec<(f64, Design)>>,
}

impl Solver for LoggingSearch {
    fn solve(
        &self,
        evaluator: &mut Evaluator<'_>,
        rng: &mut ChaCha8Rng,
        _starts: &[Vec<f64>],
    ) -> SolverOutput {
        let problem = evaluator.problem();
        while !evaluator.exhausted() {
            let z = problem.random_point(rng);
            let value = evaluator.value(&z);
            self.log.borrow_mut().push((value, problem.design(&z)));
        }
        SolverOutput {
            stop: StopReason::Budget,
            candidates: Vec::new(),
        }
    }
}

#[test]
fn hitting_times_and_budget_designs_match_a_per_evaluation_log() {
    let configuration = Configuration::PAPER;
    let objective = common::paper_objective(configuration);
    let problem = Problem::new(objective, &common::LOWER, &common::UPPER, &BTreeMap::new());
    let solver = LoggingSearch {
        log: RefCell::new(Vec::new()),
    };
    let budget = 12_345;
    let outcome = solve::run(&solver, &problem, budget, &mut common::rng(7));
    let log = solver.log.into_inner();
    assert_eq!(log.len() as u64, budget);

    // Brute force: for every grid target from 100 down to the best, the first evaluation (1-based)
    // whose running minimum is at or below it.
    let mut running = f64::INFINITY;
    let minima: Vec<f64> = log
        .iter()
        .map(|(v, _)| {
            running = running.min(*v);
            running
        })
        .collect();
    let best = *minima.last().unwrap();
    assert!(minima[0] > 100.0, "the first design is penalized");
    let mut expected = Vec::new();
    for k in (K_MIN..=2 * TARGETS_PER_DECADE).rev() {
        let t = 10f64.powf(f64::from(k) / f64::from(TARGETS_PER_DECADE));
        if t < best {
            break;
        }
        let at = minima.iter().position(|m| *m <= t).unwrap();
        expected.push((t, at as u64 + 1, minima[at]));
    }
    let hits = anytime::hits(&outcome.trace);
    let got: Vec<(f64, u64, f64)> = hits
        .iter()
        .map(|h| (h.target, h.evaluations, h.objective))
        .collect();
    assert!(got.len() > 10, "{got:?}");
    assert_eq!(got, expected);

    // Budget rows: the best design among the first B evaluations, then the run's end.
    let rows = anytime::at_budgets(&outcome, problem.objective(), 401);
    assert_eq!(
        rows.len(),
        3,
        "1e3 and 1e4 lie below the total, 1e5 does not"
    );
    let budgets: Vec<u64> = FIXED_BUDGETS
        .iter()
        .copied()
        .filter(|&b| b < budget)
        .chain([budget])
        .collect();
    assert_eq!(budgets, [1_000, 10_000, budget]);
    for (row, b) in rows.iter().zip(budgets) {
        assert_eq!(row.budget, b);
        let (i, (value, design)) = log[..b as usize]
            .iter()
            .enumerate()
            .min_by(|x, y| x.1.0.total_cmp(&y.1.0).then(x.0.cmp(&y.0)))
            .unwrap();
        let m = metrics::evaluate(problem.objective(), design, 401);
        assert_eq!(row.objective, *value);
        assert_eq!(row.max_err_deg, m.max_err_deg);
        assert_eq!(row.status, m.status);
        if b < budget {
            assert_eq!(row.evaluations, i as u64 + 1);
        } else {
            assert_eq!(row.evaluations, budget);
        }
    }
}
