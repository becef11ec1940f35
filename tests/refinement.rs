//! Refinements that finish (issue 27, item 4): a least-squares chain stage that has refined what it
//! was handed hands the rest of its share to the next stage, and a minimax result always carries
//! its certificate, certified once the exchange has converged. Each on a one-variable problem
//! whose answer is located independently by golden section.

mod common;

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

use common::*;
use rand_chacha::ChaCha8Rng;
use steerbench::model::{Configuration, metrics};
use steerbench::solve::chain::Chain;
use steerbench::solve::sqp::{Sqp, SqpObjective, SqpSettings};
use steerbench::solve::{
    CERTIFICATE_TOLERANCE_DEG, Evaluator, Problem, Solver, SolverOutput, StopReason, run,
};

fn sqp(objective: SqpObjective) -> Sqp {
    Sqp {
        settings: SqpSettings {
            objective,
            ..SqpSettings::default()
        },
    }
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

/// The paper's problem with only `beta` free, within 2 degrees of the public design's.
fn beta_problem() -> Problem {
    let objective = paper_objective(Configuration::PAPER);
    let fixed: BTreeMap<usize, f64> = (0..5).map(|i| (i, PUBLIC_DESIGN[i])).collect();
    let mut lower = LOWER;
    let mut upper = UPPER;
    lower[5] = PUBLIC_DESIGN[5] - 2.0;
    upper[5] = PUBLIC_DESIGN[5] + 2.0;
    Problem::new(objective, &lower, &upper, &fixed)
}

/// A stage that records the evaluations it was left (its limit minus what was used on entry),
/// spends `spend` of them at its first start and stops `converged`.
struct Probe {
    left: Arc<Mutex<Option<u64>>>,
    spend: u64,
}

impl Solver for Probe {
    fn solve(
        &self,
        evaluator: &mut Evaluator<'_>,
        _rng: &mut ChaCha8Rng,
        starts: &[Vec<f64>],
    ) -> SolverOutput {
        *self.left.lock().unwrap() = Some(evaluator.limit() - evaluator.used());
        for _ in 0..self.spend {
            evaluator.value(&starts[0]);
        }
        SolverOutput {
            stop: StopReason::Converged,
            candidates: starts.to_vec(),
        }
    }
}

/// What a stage that stops early leaves of its share moves on: a first stage that spends 50 of its
/// 1800 and converges leaves the second all but those 50. A least-squares stage multistarts to
/// the end of its share (its random restarts find basins the stage before missed), refining the
/// start it was handed to the minimizer of `F` (located by golden section) on the way.
#[test]
fn a_stage_that_stops_early_hands_its_share_on_and_sqp_spends_its_own() {
    let problem = beta_problem();
    let f = |beta: f64| {
        let mut x = PUBLIC_DESIGN;
        x[5] = beta;
        problem.objective().value(&x)
    };
    let beta_star = golden(f, problem.lower()[0], problem.upper()[0], 1e-10);
    let budget = 2_000;
    let start = vec![problem.lower()[0] + 0.5];
    let probe = |left: &Arc<Mutex<Option<u64>>>, spend| {
        Box::new(Probe {
            left: left.clone(),
            spend,
        }) as Box<dyn Solver + Send + Sync>
    };

    let (first, second) = (Arc::new(Mutex::new(None)), Arc::new(Mutex::new(None)));
    let chain = Chain {
        stages: vec![(probe(&first, 50), 0.9), (probe(&second, 0), 0.1)],
    };
    let mut evaluator = Evaluator::new(&problem, budget);
    chain.solve(&mut evaluator, &mut rng(3), std::slice::from_ref(&start));
    assert_eq!(first.lock().unwrap().expect("the first ran"), 1_800);
    assert_eq!(second.lock().unwrap().expect("the second ran"), budget - 50);

    let left = Arc::new(Mutex::new(None));
    let chain = Chain {
        stages: vec![
            (
                Box::new(sqp(SqpObjective::LeastSquares)) as Box<dyn Solver + Send + Sync>,
                0.9,
            ),
            (probe(&left, 0), 0.1),
        ],
    };
    let mut evaluator = Evaluator::new(&problem, budget);
    chain.solve(&mut evaluator, &mut rng(3), std::slice::from_ref(&start));
    let left = left.lock().unwrap().expect("the probe ran");
    // sqp spends its 1800 to the end (restarting), overshooting by a few trials at most.
    assert!((150..=200).contains(&left), "the probe is left {left}");
    let (_, z) = evaluator.best().expect("evaluated");
    assert!((z[0] - beta_star).abs() <= 1e-5, "{} vs {beta_star}", z[0]);
}

/// The minimax result always carries a computed certificate: cut short by the budget it is not
/// certified (the exchange still promised a reduction), given enough it is, at the minimax
/// optimum located by golden section on the metrics' max error.
#[test]
fn a_minimax_result_is_certified_once_the_exchange_converges() {
    let problem = beta_problem();
    let objective = problem.objective().clone();
    let error = |beta: f64| {
        let mut x = PUBLIC_DESIGN;
        x[5] = beta;
        metrics::evaluate(&objective, &x, 401).max_err_deg
    };
    let beta_star = golden(error, problem.lower()[0], problem.upper()[0], 1e-10);
    let reference = error(beta_star);

    // Budgets that end the exchange before it converges: every result that has not reached the
    // optimum says so.
    let mut cut_short = 0;
    for budget in 1..=400 {
        let outcome = run(&sqp(SqpObjective::Minimax), &problem, budget, &mut rng(1));
        let Some(certificate) = outcome.certificate else {
            continue; // no feasible point assessed yet
        };
        assert!(
            !certificate.gap_deg.is_nan(),
            "budget {budget}: the certificate is computed: {certificate:?}"
        );
        let got = metrics::evaluate(&objective, &outcome.design, 401).max_err_deg;
        if got > reference + CERTIFICATE_TOLERANCE_DEG {
            assert!(
                !certificate.certified(),
                "budget {budget}: {got} > {reference} certified: {certificate:?}"
            );
            cut_short += 1;
        }
    }
    assert!(cut_short > 0, "no budget cut the exchange short");

    let full = run(&sqp(SqpObjective::Minimax), &problem, 3_000, &mut rng(1));
    let certificate = full.certificate.expect("a certificate");
    assert!(certificate.certified(), "{certificate:?}");
    assert!(certificate.gap_deg.abs() <= CERTIFICATE_TOLERANCE_DEG);
    let got = metrics::evaluate(&objective, &full.design, 401).max_err_deg;
    assert!(
        (got - reference).abs() <= 1e-6 * reference,
        "{got} vs golden section {reference}"
    );
}

/// The exchange's error gradients on the four-bar and the rack and pinion (both turns, 35 deg
/// floor), as `tests/sweep_error.rs` checks them on the six-bar: central differences of the
/// dense sweep's own sample errors, at designs where minimax runs of issue 27 stopped.
#[test]
fn sweep_error_gradients_of_the_four_bar_and_the_rack_match_central_differences() {
    use steerbench::model::Alignment;
    assert_sweep_gradients(&[
        (
            "four_bar",
            vec![-1],
            vec![8.0, 72.27528672828758, 257.32317066681384],
            Alignment::None,
        ),
        (
            "rack_pinion",
            vec![-1, -1],
            vec![
                11.524114278676056,
                49.99999991929621,
                69.99999999589085,
                -8.100449309504071,
                255.94411417735915,
            ],
            Alignment::None,
        ),
    ]);
}

/// Issue 27's aligned four-bar (-1): at `a = 8`, `beta = 249.2336`, where both minimax chains
/// stop with a gap of 1e-9 deg at 0.6127 deg while the error falls to 0.5217 at `beta = 249.43`,
/// the right-turn error gradients in `a` and `beta` disagree with central differences (about
/// 390 of 401 right-turn samples each, of opposite sign: -7.9e-4 against +7.5e-4 at inner 3.3
/// deg); the left turn's agreed. The cause: `d delta_o / d delta_i` was read off the Jacobian's
/// `beta` column, which under alignment also carries the rod's re-set; it is now `beta`'s rate
/// at a fixed rod (`Linearization::arm_angle_rates`).
#[test]
fn aligned_four_bar_right_turn_gradients_match_central_differences() {
    use steerbench::model::Alignment;
    assert_sweep_gradients(&[
        (
            "four_bar",
            vec![-1],
            vec![8.0, 70.32705294, 249.23356938],
            Alignment::Toe,
        ),
        // Aligned designs of results/mechanisms-aligned (ok runs): the right tie rod re-set.
        (
            "rack_pinion",
            vec![1, -1],
            vec![
                16.739183697352416,
                10.133618537672618,
                49.34194149767302,
                -6.843184695472298,
                243.90956856574502,
            ],
            Alignment::Toe,
        ),
        // A six-bar whose right turn reaches full lock (one that locks moves its samples with
        // its reach, which the fixed-parameter gradient does not follow: sweep_error.rs).
        (
            "six_bar",
            vec![-1, -1, -1],
            vec![
                8.000000000000158,
                40.67497719623471,
                11.340032727811053,
                19.999999999992472,
                -0.9964067754145071,
                305.2679732931326,
            ],
            Alignment::Toe,
        ),
    ]);
}

/// Every sample's error gradient against central differences of the dense sweep, per case
/// (mechanism, signs, its variables, alignment), both turns, 35 deg floor.
fn assert_sweep_gradients(cases: &[(&str, Vec<i64>, Vec<f64>, steerbench::model::Alignment)]) {
    use steerbench::model::sweep_error::{dense_sweep, linearize_sweep};
    use steerbench::model::{Mechanism, Objective, ObjectiveSettings, Turns, Vehicle};
    let mut failures = Vec::new();
    for (name, signs, free, alignment) in cases.iter().cloned() {
        let mechanism = Mechanism::named(name);
        let objective = Objective::new(
            Vehicle::default(),
            &ObjectiveSettings {
                turns: Turns::Both,
                min_transmission_deg: Some(35.0),
                alignment,
                ..ObjectiveSettings::default()
            },
            Configuration::of(mechanism, &signs).unwrap(),
        );
        let x = mechanism.design_of(&free);
        let sweep = dense_sweep(&objective, &x);
        let lin = linearize_sweep(&objective, &x, &sweep);
        for j in 0..x.len() {
            if x[j] == 0.0 {
                continue;
            }
            let h = 1e-6 * (1.0 + x[j].abs());
            let (mut up, mut down) = (x, x);
            up[j] += h;
            down[j] -= h;
            let (su, sd) = (dense_sweep(&objective, &up), dense_sweep(&objective, &down));
            for (k, s) in sweep.samples.iter().enumerate() {
                let fd = (su.samples[k].error_deg - sd.samples[k].error_deg) / (2.0 * h);
                let exact = lin.error_gradients[(k, j)];
                if (fd - exact).abs() > 1e-4 * (1.0 + exact.abs()) {
                    failures.push(format!(
                        "{name} {alignment:?} {:?} point {} (inner {:.3}) variable {j}: exact {exact}, differences {fd}",
                        s.turn, s.index, s.inner_deg
                    ));
                }
            }
        }
    }
    let mut kinds = BTreeMap::new();
    for f in &failures {
        let key: String = f.split(" point ").next().unwrap().to_string()
            + " v"
            + f.split("variable ")
                .nth(1)
                .unwrap()
                .split(':')
                .next()
                .unwrap();
        *kinds.entry(key).or_insert(0) += 1;
    }
    for (k, n) in &kinds {
        println!("{n} x {k}");
    }
    for f in failures.iter().take(12) {
        println!("{f}");
    }
    assert!(failures.is_empty(), "{} mismatches", failures.len());
}
