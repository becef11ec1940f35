//! The exact Jacobians of the residual vector and of the constraints against central finite
//! differences, at many random designs in every configuration and under both pivot readings.

mod common;

use common::*;
use nalgebra::DMatrix;
use steerbench::model::{
    Configuration, Design, Objective, ObjectiveSettings, Pivot, Turns, Vehicle,
};

/// Central differences of a vector function, step relative to each variable's scale.
fn central_differences(f: impl Fn(&Design) -> Vec<f64>, x: &Design) -> DMatrix<f64> {
    let rows = f(x).len();
    let mut jacobian = DMatrix::zeros(rows, 6);
    for j in 0..6 {
        let h = 1e-6 * x[j].abs().max(1.0);
        let (mut plus, mut minus) = (*x, *x);
        plus[j] += h;
        minus[j] -= h;
        let (fp, fm) = (f(&plus), f(&minus));
        for i in 0..rows {
            jacobian[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    jacobian
}

/// Every entry agrees to 1e-6 relative to the larger of the entry and its row's scale, plus the
/// rounding error of the central difference itself: about `2.2e-16 |r_i| / h` with `h >= 1e-6`,
/// allowed as `1e-9 |r_i|` (it dominates for a large penalty row whose derivative is tiny).
fn assert_close(exact: &DMatrix<f64>, numeric: &DMatrix<f64>, values: &[f64], what: &str) {
    assert_eq!(exact.shape(), numeric.shape());
    for i in 0..exact.nrows() {
        let scale = numeric.row(i).amax().max(exact.row(i).amax()).max(1e-8);
        for j in 0..exact.ncols() {
            let (e, n) = (exact[(i, j)], numeric[(i, j)]);
            assert!(
                (e - n).abs() <= 1e-6 * scale + 1e-9 * values[i].abs(),
                "{what}: d r[{i}] / d x[{j}]: exact {e}, numeric {n}"
            );
        }
    }
}

fn settings_under_test() -> [ObjectiveSettings; 2] {
    [
        ObjectiveSettings::default(),
        ObjectiveSettings {
            turns: Turns::Both,
            min_transmission_deg: Some(35.0),
            ..ObjectiveSettings::default()
        },
    ]
}

#[test]
fn jacobians_match_central_differences_at_assembling_designs() {
    let mut rng = rng(10);
    let mut checked = 0;
    for pivot in [Pivot::Offset, Pivot::ForeAft] {
        let vehicle = Vehicle {
            pivot,
            ..Vehicle::default()
        };
        for configuration in Configuration::all() {
            for settings in settings_under_test() {
                let objective = Objective::new(vehicle, &settings, configuration);
                for _ in 0..4 {
                    let Some(x) = random_assembling_design(&mut rng, &vehicle, configuration, 1e-3)
                    else {
                        continue;
                    };
                    check(&objective, &x);
                    checked += 1;
                }
            }
        }
    }
    assert!(checked >= 100, "only {checked} designs checked");
}

#[test]
fn jacobians_match_central_differences_where_the_penalty_acts() {
    // Designs whose every constraint is violated or met by a clear margin, so that max(0, g)
    // and the square roots are smooth on the scale of the finite-difference step (1e-6): the
    // triangle terms of eq. 15 by 5 cm^2, the transmission terms (|cos mu| - cos floor, no unit)
    // by 1e-3. Some triangle term must be violated, and under the floor some transmission term
    // too, so that every kind of penalty row is checked where it acts.
    let mut rng = rng(11);
    let mut checked = [0usize; 2];
    for configuration in Configuration::all() {
        for (s, settings) in settings_under_test().into_iter().enumerate() {
            let objective = Objective::new(Vehicle::default(), &settings, configuration);
            // The first rows of the constraints are the three triangle terms per precision point
            // (one Ackermann residual per point is the difference of the two counts).
            let triangles = 3 * (objective.residual_count() - objective.constraint_count());
            let mut tries = 0;
            let wanted = 6 * (configuration_index(configuration) + 1);
            while tries < 20_000 && checked[s] < wanted {
                tries += 1;
                let x = random_design(&mut rng, 0.2);
                let lin = objective.linearize(&x);
                let (triangle, transmission) = lin.constraints.as_slice().split_at(triangles);
                let clear = triangle.iter().all(|g| g.abs() > 5.0)
                    && transmission.iter().all(|q| q.abs() > 1e-3);
                let acts = triangle.iter().any(|&g| g > 0.0)
                    && (settings.min_transmission_deg.is_none()
                        || transmission.iter().any(|&q| q > 0.0));
                if clear && acts {
                    check(&objective, &x);
                    checked[s] += 1;
                }
            }
        }
    }
    assert!(checked[0] >= 48, "only {} designs checked", checked[0]);
    // Both turns with a transmission floor: the rows the old filter never reached.
    assert!(
        checked[1] >= 24,
        "only {} designs checked under both turns and the floor",
        checked[1]
    );
}

fn configuration_index(configuration: Configuration) -> usize {
    Configuration::all()
        .iter()
        .position(|&c| c == configuration)
        .unwrap()
}

fn check(objective: &Objective, x: &Design) {
    let lin = objective.linearize(x);
    let residuals = |y: &Design| objective.linearize(y).residuals.iter().copied().collect();
    let constraints = |y: &Design| objective.linearize(y).constraints.iter().copied().collect();
    assert_close(
        &lin.jacobian,
        &central_differences(residuals, x),
        lin.residuals.as_slice(),
        &format!("residuals at {x:?}"),
    );
    assert_close(
        &lin.constraint_jacobian,
        &central_differences(constraints, x),
        lin.constraints.as_slice(),
        &format!("constraints at {x:?}"),
    );
    // The gradient of F is 2 J^T r.
    let gradient = 2.0 * lin.jacobian.transpose() * &lin.residuals;
    let value = |y: &Design| vec![objective.value(y)];
    let numeric = central_differences(value, x);
    for j in 0..6 {
        let scale = gradient.amax().max(1e-10);
        assert!(
            (gradient[j] - numeric[(0, j)]).abs() <= 1e-6 * scale,
            "dF/dx[{j}] at {x:?}"
        );
    }
}
