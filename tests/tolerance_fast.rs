//! The tolerance analysis's fast paths against plain ones: its allocation-free sweep against the
//! metrics' sweep, bit for bit, on random built linkages of every mechanism; the whole analysis
//! against a serial reference written as the analysis was first written (every built linkage by
//! `metrics::sweep_linkage`); its exact first-order model against central differences; and its
//! independence of the thread count.

mod common;

use common::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use steerbench::model::tolerance::{self, Adjust, FirstOrder, Sweeper, Tolerance};
use steerbench::model::{
    Configuration, Design, Mechanism, Objective, ObjectiveSettings, Turns, Vehicle, metrics,
};

/// A good design of each mechanism (the six-bar's public design; optima of the others).
fn designs() -> Vec<(Configuration, Design)> {
    vec![
        (Configuration::PAPER, PUBLIC_DESIGN),
        (
            Configuration::of(Mechanism::named("four_bar"), &[-1]).unwrap(),
            Mechanism::named("four_bar").design_of(&[8.0, 70.57814, 250.39307]),
        ),
        (
            Configuration::of(Mechanism::named("rack_pinion"), &[1, -1]).unwrap(),
            Mechanism::named("rack_pinion").design_of(&[
                15.802252600326838,
                10.050350406005373,
                50.083772632574856,
                -5.993964411159651,
                243.4609068483776,
            ]),
        ),
    ]
}

/// The objective of `configuration` with `turns` and an optional transmission floor.
fn objective(configuration: Configuration, turns: Turns, floor: Option<f64>) -> Objective {
    let settings = ObjectiveSettings {
        turns,
        min_transmission_deg: floor,
        ..ObjectiveSettings::default()
    };
    Objective::new(Vehicle::default(), &settings, configuration)
}

/// A built linkage's dimensions uniform in a box of `scale` times 0.05 cm / 0.1 deg.
fn random_point(rng: &mut ChaCha8Rng, p0: &[f64], widths: &[f64], scale: f64) -> Vec<f64> {
    p0.iter()
        .zip(widths)
        .map(|(v, w)| v + scale * w * rng.random_range(-1.0..=1.0))
        .collect()
}

#[test]
fn the_fast_sweep_is_the_metrics_sweep_bit_for_bit() {
    let mut rng = rng(28);
    let mut statuses = [0usize; 2];
    for (configuration, x) in designs() {
        for turns in [Turns::Left, Turns::Both] {
            // A floor some built linkages break, and none.
            for floor in [None, Some(30.0)] {
                let objective = objective(configuration, turns, floor);
                let sweeper = Sweeper::new(&objective);
                let p0 = tolerance::nominal(&objective, &x);
                let widths = Tolerance::new(0.05, 0.1).widths(configuration.mechanism());
                for adjust in [Adjust::Toe, Adjust::None] {
                    // Wide boxes too, where linkages lock, fail to assemble or flip.
                    for scale in [0.0, 1.0, 40.0, 400.0] {
                        for _ in 0..6 {
                            let p = random_point(&mut rng, &p0, &widths, scale);
                            let linkage = tolerance::built(&objective, &p, adjust);
                            let (m, ok) = tolerance::error_of(&objective, &linkage);
                            let fast = sweeper.sweep(&linkage, true);
                            assert_eq!(
                                (fast.max_abs_deg.to_bits(), fast.ok),
                                (m.to_bits(), ok),
                                "{configuration} {turns:?} {floor:?} {adjust:?} at {p:?}: {} against {m}",
                                fast.max_abs_deg
                            );
                            assert_eq!(
                                sweeper.sweep(&linkage, false).max_abs_deg.to_bits(),
                                m.to_bits()
                            );
                            statuses[usize::from(ok)] += 1;
                        }
                    }
                }
            }
        }
    }
    // Both statuses were met.
    assert!(statuses[0] > 10 && statuses[1] > 10, "{statuses:?}");
}

/// The analysis as it was first written: serial, every built linkage swept by the metrics, each
/// candidate of the climb a fresh vector. Returns (worst, worst point, search beaten, p50, p95, ok
/// fraction).
fn reference_analysis(
    objective: &Objective,
    x: &Design,
    widths: &[f64],
    tolerance: &Tolerance,
    seed: u64,
) -> (f64, Vec<f64>, bool, f64, f64, f64) {
    let p0 = tolerance::nominal(objective, x);
    let n = p0.len();
    let m = |p: &[f64]| {
        tolerance::error_of(objective, &tolerance::built(objective, p, tolerance.adjust))
    };
    let free: Vec<usize> = (0..n).filter(|&j| widths[j] > 0.0).collect();
    let mut vertices: Vec<(f64, Vec<f64>)> = (0..1usize << free.len())
        .map(|bits| {
            let mut p = p0.clone();
            for (k, &j) in free.iter().enumerate() {
                p[j] += if bits >> k & 1 == 1 {
                    widths[j]
                } else {
                    -widths[j]
                };
            }
            (m(&p).0, p)
        })
        .collect();
    vertices.sort_by(|a, b| b.0.total_cmp(&a.0));
    let (mut worst, mut worst_point) = vertices[0].clone();
    for (start_err, start) in vertices.iter().take(4) {
        let (mut err, mut p) = (*start_err, start.clone());
        let mut step: Vec<f64> = widths.iter().map(|w| 0.5 * w).collect();
        for _ in 0..12 {
            let mut moved = true;
            while moved {
                moved = false;
                for &j in &free {
                    for sign in [1.0, -1.0] {
                        let mut q = p.clone();
                        q[j] = (q[j] + sign * step[j]).clamp(p0[j] - widths[j], p0[j] + widths[j]);
                        if q[j] == p[j] {
                            continue;
                        }
                        let (e, _) = m(&q);
                        if e > err {
                            (err, p) = (e, q);
                            moved = true;
                        }
                    }
                }
            }
            step.iter_mut().for_each(|s| *s *= 0.5);
        }
        if err > worst {
            (worst, worst_point) = (err, p);
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut errors = Vec::new();
    let mut ok = 0usize;
    let mut beaten = false;
    for _ in 0..tolerance.samples {
        let p: Vec<f64> = (0..n)
            .map(|j| p0[j] + widths[j] * rng.random_range(-1.0..=1.0))
            .collect();
        let (e, is_ok) = m(&p);
        ok += usize::from(is_ok);
        if e > worst {
            (worst, worst_point) = (e, p);
            beaten = true;
        }
        errors.push(e);
    }
    errors.sort_by(f64::total_cmp);
    let quantile = |q: f64| {
        let h = q * (errors.len() - 1) as f64;
        let (lo, frac) = (h.floor() as usize, h.fract());
        let hi = (lo + 1).min(errors.len() - 1);
        errors[lo] + frac * (errors[hi] - errors[lo])
    };
    (
        worst,
        worst_point,
        beaten,
        quantile(0.5),
        quantile(0.95),
        ok as f64 / tolerance.samples as f64,
    )
}

#[test]
fn the_analysis_is_the_plain_serial_analysis() {
    let mut cases = 0;
    for (configuration, x) in designs() {
        for (turns, floor) in [(Turns::Left, None), (Turns::Both, Some(30.0))] {
            let objective = objective(configuration, turns, floor);
            for adjust in [Adjust::Toe, Adjust::None] {
                let settings = Tolerance {
                    adjust,
                    samples: 150,
                    ..Tolerance::new(0.05, 0.1)
                };
                let mut widths = settings.widths(configuration.mechanism());
                // The six-bar's box in six of its dimensions, to keep the reference short.
                if widths.len() > 8 {
                    for j in [1, 4, 6, 8, 9] {
                        widths[j] = 0.0;
                    }
                }
                // A wider box, so that samples break the floor.
                let widths: Vec<f64> = widths.iter().map(|w| 4.0 * w).collect();
                let report = tolerance::analyse_box(&objective, &x, &widths, &settings, 11);
                let (worst, point, beaten, p50, p95, ok) =
                    reference_analysis(&objective, &x, &widths, &settings, 11);
                let label = format!("{configuration} {turns:?} {adjust:?}");
                assert_eq!(report.worst_err_deg, worst, "{label}");
                assert_eq!(report.worst_point, point, "{label}");
                assert_eq!(report.search_beaten, beaten, "{label}");
                assert_eq!(report.p50_err_deg, p50, "{label}");
                assert_eq!(report.p95_err_deg, p95, "{label}");
                assert_eq!(report.ok_fraction, ok, "{label}");
                cases += 1;
            }
        }
    }
    assert_eq!(cases, 12);
}

/// The signed errors of a built linkage at the sweep's points, left turns then (with both
/// turns) right turns, by the metrics.
fn sweep_errors(objective: &Objective, p: &[f64], adjust: Adjust) -> Vec<f64> {
    let linkage = tolerance::built(objective, p, adjust);
    let sweep = metrics::sweep_linkage(objective, &linkage, objective.settings().sweep_points);
    let right: &[metrics::SweepPoint] = match objective.settings().turns {
        Turns::Left => &[],
        Turns::Both => &sweep.right,
    };
    sweep
        .left
        .iter()
        .chain(right)
        .map(|p| p.error_deg)
        .collect()
}

/// The exact gradients against central differences: the model's own of step 1e-4 (truncation
/// error `h^2 eps''' / 6`) to 1e-6 of the largest gradient in that dimension, and a
/// fourth-order stencil of step 1e-3 (truncation `h^4 eps^(5) / 30`, rounding about 1e-13 / h)
/// to 1e-8 of it in the left turn. The public design locks in a right turn, so the right turn's
/// gradients carry the motion of its reach.
#[test]
fn the_exact_first_order_model_agrees_with_central_differences() {
    let h = 1e-3;
    for (configuration, x) in designs() {
        for turns in [Turns::Left, Turns::Both] {
            let objective = objective(configuration, turns, None);
            for adjust in [Adjust::Toe, Adjust::None] {
                let exact = FirstOrder::exact(&objective, &x, adjust);
                let differences = FirstOrder::of(&objective, &x, adjust);
                assert_eq!(exact.nominal, differences.nominal);
                assert_eq!(exact.errors, differences.errors);
                assert_eq!(exact.left, differences.left);
                let names = configuration.mechanism().built_dimensions();
                let linkage = tolerance::built(&objective, &exact.nominal, adjust);
                let locks = turns == Turns::Both
                    && metrics::sweep_linkage(&objective, &linkage, 401).right_locks;
                let mut worst = [0.0_f64; 2];
                for (j, (e, d)) in exact
                    .gradients
                    .iter()
                    .zip(&differences.gradients)
                    .enumerate()
                {
                    let at = |t: f64| {
                        let mut p = exact.nominal.clone();
                        p[j] += t;
                        sweep_errors(&objective, &p, adjust)
                    };
                    let (p1, m1, p2, m2) = (at(h), at(-h), at(2.0 * h), at(-2.0 * h));
                    let scale = e.iter().fold(1e-12_f64, |s, g| s.max(g.abs()));
                    for (k, (a, b)) in e.iter().zip(d).enumerate() {
                        let fourth = (8.0 * (p1[k] - m1[k]) - (p2[k] - m2[k])) / (12.0 * h);
                        let (second, fourth_err) =
                            ((a - b).abs() / scale, (a - fourth).abs() / scale);
                        worst = [worst[0].max(second), worst[1].max(fourth_err)];
                        // A right turn that locks: its reach (the largest inner angle of the
                        // march, up to the lock's square-root singularity) makes the errors only
                        // piecewise smooth at the stencils' scale, where the two stencils differ
                        // by up to 1e-3 of the scale on the public design; checked loosely
                        // against the better of the two.
                        assert!(
                            if k < exact.left {
                                second <= 1e-6 && fourth_err <= 1e-8
                            } else if !locks {
                                // Near straight ahead the right turn's points change how they
                                // are found within the wider stencil: the better of the two.
                                second.min(fourth_err) <= 1e-6
                            } else {
                                second.min(fourth_err) <= 1e-4
                            },
                            "{configuration} {turns:?} {adjust:?} d eps_{k} / d {}: {a} against \
                             {b} (second order) and {fourth} (fourth order)",
                            names[j]
                        );
                    }
                }
                println!("{configuration} {turns:?} {adjust:?} (locks {locks}): {worst:?}");
                // The adjusted rod's gradient is 0: the re-set undoes it.
                if adjust == Adjust::Toe {
                    let rod = names.iter().position(|n| *n == "b_R" || *n == "b").unwrap();
                    assert!(exact.gradients[rod].iter().all(|&g| g == 0.0));
                }
            }
        }
    }
}

#[test]
fn the_analysis_does_not_depend_on_the_thread_count() {
    let (configuration, x) = designs()[2];
    let objective = objective(configuration, Turns::Both, Some(30.0));
    let settings = Tolerance {
        samples: 200,
        ..Tolerance::new(0.05, 0.1)
    };
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| tolerance::analyse(&objective, &x, &settings, 5))
    };
    let one = on(1);
    assert_eq!(one, on(3));
    assert!(one.worst_err_deg > one.nominal_err_deg);
}
