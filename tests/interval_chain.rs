//! The inclusion property of `steerbench::model::interval_chain` against the `f64` model: at
//! thousands of random points of random boxes of every built-in mechanism and configuration
//! (both turns, the floor, alignment, both pivot readings), every enclosure holds the `f64`
//! model's value at the point (`Objective::breakdown`, `Objective::linearize`, the metrics' left
//! sweep), and the interval gradient holds the exact Jacobian's gradient `2 J^T r`. Plus
//! hand-made cases.

// Lockstep loops index several enclosures and model values by one index.
#![allow(clippy::needless_range_loop)]

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use steerbench::model::design::N_VARS;
use steerbench::model::interval::Interval;
use steerbench::model::interval_chain::{DesignBox, IntervalModel};
use steerbench::model::{
    Alignment, Configuration, Design, Mechanism, Objective, ObjectiveSettings, Pivot, Turns,
    Vehicle, metrics,
};

/// The settings each mechanism is checked under.
fn variants() -> Vec<(Vehicle, ObjectiveSettings)> {
    let base = ObjectiveSettings::default();
    let both = ObjectiveSettings {
        turns: Turns::Both,
        min_transmission_deg: Some(35.0),
        ..base
    };
    let fore_aft = Vehicle {
        pivot: Pivot::ForeAft,
        ..Vehicle::default()
    };
    vec![
        (Vehicle::default(), base),
        (Vehicle::default(), both),
        (
            Vehicle::default(),
            ObjectiveSettings {
                alignment: Alignment::Toe,
                ..both
            },
        ),
        (
            fore_aft,
            ObjectiveSettings {
                turns: Turns::Both,
                ..base
            },
        ),
    ]
}

/// A random box in the mechanism's default bounds (its width a random fraction of each range,
/// from 1e-7 to 0.3) and random points in it.
fn random_box(mechanism: Mechanism, rng: &mut ChaCha8Rng) -> DesignBox {
    let (lower, upper) = mechanism.default_bounds();
    let scale = [1e-7, 1e-4, 1e-2, 0.1, 0.3][rng.random_range(0..5)];
    let mut x = [Interval::point(0.0); N_VARS];
    for &i in mechanism.variables() {
        let range = upper[i] - lower[i];
        let width = range * scale * rng.random_range(0.0..1.0);
        let lo = rng.random_range(lower[i]..upper[i] - width);
        x[i] = Interval::new(lo, lo + width);
    }
    x
}

fn random_point(x: &DesignBox, rng: &mut ChaCha8Rng) -> Design {
    x.map(|i| match rng.random_range(0..6) {
        0 => i.lo,
        1 => i.hi,
        _ if i.lo < i.hi => rng.random_range(i.lo..i.hi),
        _ => i.lo,
    })
}

fn check(what: &str, enclosure: Interval, value: f64, x: &Design) {
    assert!(
        enclosure.contains(value),
        "{what}: {value:e} outside {enclosure} at {x:?}"
    );
}

/// Containment up to a tolerance, for the gradient (its `f64` value carries rounding errors of
/// the sums `2 J^T r`).
fn check_near(what: &str, enclosure: Interval, value: f64, x: &Design) {
    let tol = 1e-9 * (1.0 + value.abs());
    assert!(
        enclosure.lo - tol <= value && value <= enclosure.hi + tol,
        "{what}: {value:e} outside {enclosure} at {x:?}"
    );
}

#[test]
fn enclosures_hold_the_f64_model_at_random_points_of_random_boxes() {
    let mut rng = ChaCha8Rng::seed_from_u64(30);
    let mut points = 0;
    for name in ["four_bar", "rack_pinion", "six_bar"] {
        let mechanism = Mechanism::named(name);
        for (vehicle, settings) in variants() {
            for configuration in Configuration::all_of(mechanism) {
                let objective = Objective::new(vehicle, &settings, configuration);
                let model = IntervalModel::new(&objective).unwrap();
                let rows = mechanism.constraint_rows();
                let joints = mechanism.joints().len();
                let n = objective.precision_deg().len();
                for _ in 0..12 {
                    let x_box = random_box(mechanism, &mut rng);
                    let parts = model.parts(&x_box);
                    let mv = model.objective_enclosure(&x_box).0;
                    let dual = model.parts(&IntervalModel::duals(&x_box)).objective;
                    let residuals = model.residuals(&x_box);
                    let deltas: Vec<f64> = (0..=10).map(|j| 4.0 * j as f64).collect();
                    let at: Vec<_> = deltas
                        .iter()
                        .map(|&d| {
                            let di = Interval::point(d);
                            let wide = Interval::new(d - 0.3, d + 0.01);
                            (
                                model.error_deg(&x_box, di),
                                model.error_deg(&x_box, wide),
                                model.outer_deg(&x_box, di),
                                model.transmission_deg(&x_box, di),
                            )
                        })
                        .collect();
                    let rows_at: Vec<_> = objective
                        .precision_deg()
                        .iter()
                        .map(|&d| {
                            let di = Interval::point(d);
                            (model.rows(&x_box, di), model.floor_terms(&x_box, di))
                        })
                        .collect();
                    for _ in 0..6 {
                        let x = random_point(&x_box, &mut rng);
                        points += 1;
                        let breakdown = objective.breakdown(&x);
                        check("F", parts.objective, breakdown.objective, &x);
                        check("F mean value", mv, breakdown.objective, &x);
                        check("F dual", dual.v, breakdown.objective, &x);
                        check("ackermann", parts.ackermann, breakdown.ackermann, &x);
                        check("penalty", parts.penalty, breakdown.penalty, &x);
                        let lin = objective.linearize(&x);
                        for k in 0..n {
                            check("f_k", residuals[k], lin.residuals[k], &x);
                            let (g, q) = &rows_at[k];
                            for j in 0..rows {
                                check("g", g[j], lin.constraints[rows * k + j], &x);
                            }
                            for j in 0..q.len() {
                                let row = rows * n + joints * k + j;
                                check("q", q[j], lin.constraints[row], &x);
                            }
                        }
                        let gradient = lin.jacobian.transpose() * &lin.residuals * 2.0;
                        for i in 0..N_VARS {
                            check_near("dF/dx", dual.g[i], gradient[i], &x);
                        }
                        let sweep = metrics::left_sweep(&objective, &x, deltas.len());
                        for (j, (p, (err, err_wide, outer, mu))) in
                            sweep.iter().zip(&at).enumerate()
                        {
                            assert_eq!(p.left_deg, deltas[j]);
                            check("eps", *err, p.error_deg, &x);
                            check("eps over an angle interval", *err_wide, p.error_deg, &x);
                            check("delta_o", *outer, p.right_deg, &x);
                            for j in 0..joints {
                                check("mu", mu[j], p.transmission_deg[j], &x);
                            }
                        }
                    }
                }
            }
        }
    }
    assert!(points > 4000, "{points} points");
}

/// Hand-made: a box that certainly cannot assemble (a four-bar whose tie rod spans more than the
/// track and both arms) has every assembly row's enclosure above 0, and a point box of a design
/// that assembles has every row below 0 and an enclosure of `F` a few ulps wide.
#[test]
fn hand_made_boxes() {
    let mechanism = Mechanism::named("four_bar");
    let configuration = Configuration::all_of(mechanism)[0];
    let objective = Objective::new(
        Vehicle::default(),
        &ObjectiveSettings::default(),
        configuration,
    );
    let model = IntervalModel::new(&objective).unwrap();
    let mut x = [Interval::point(0.0); N_VARS];
    x[0] = Interval::new(8.0, 8.01);
    x[1] = Interval::new(108.0, 108.01); // > 76 + 2 * 8.01
    x[5] = Interval::new(255.0, 255.01);
    for d in [0.0, 20.0, 40.0] {
        assert!(model.rows(&x, Interval::point(d))[0].lo > 0.0);
    }
    let design: Design = [12.0, 70.0, 0.0, 0.0, 0.0, 290.0, 0.0, 0.0];
    let point = design.map(Interval::point);
    let f = model.parts(&point).objective;
    let value = objective.value(&design);
    assert!(f.contains(value));
    assert!(f.width() <= 1e-12 * value.max(1e-300) + 1e-18, "{f}");
    assert!(model.rows(&point, Interval::point(20.0))[0].hi < 0.0);
}

/// The enclosures narrow with the box: on a box of widths 0.05 cm, 0.1 cm and 0.5 deg where `F`
/// is about 2.3, every enclosure of `F` is bounded away from 0.
#[test]
fn enclosures_are_tight_on_small_boxes() {
    let mechanism = Mechanism::named("four_bar");
    let configuration = Configuration::all_of(mechanism)[0];
    let settings = ObjectiveSettings {
        turns: Turns::Both,
        ..ObjectiveSettings::default()
    };
    let objective = Objective::new(Vehicle::default(), &settings, configuration);
    let model = IntervalModel::new(&objective).unwrap();
    for (wa, wb, wbeta) in [(0.19, 1.1, 2.8), (0.05, 0.1, 0.5), (0.005, 0.01, 0.05)] {
        let mut x = [Interval::point(0.0); N_VARS];
        x[0] = Interval::new(12.2 - wa / 2.0, 12.2 + wa / 2.0);
        x[1] = Interval::new(79.9 - wb / 2.0, 79.9 + wb / 2.0);
        x[5] = Interval::new(288.3 - wbeta / 2.0, 288.3 + wbeta / 2.0);
        let parts = model.parts(&x);
        let (f, g) = model.objective_enclosure(&x);
        let r = model.residuals(&x);
        eprintln!(
            "widths {wa} {wb} {wbeta}: natural {} centred {f} gradient {} {} {}",
            parts.objective, g[0], g[1], g[5]
        );
        eprintln!(
            "  f_0 {} f_10 {} f_20 {} f_40 {}",
            r[0], r[10], r[20], r[40]
        );
        let dual = model.parts(&IntervalModel::duals(&x)).objective;
        eprintln!("  dual {} {} {}", dual.g[0], dual.g[1], dual.g[5]);
        if wa < 0.1 {
            assert!(f.lo > 1.0, "{f}");
        }
    }
}
