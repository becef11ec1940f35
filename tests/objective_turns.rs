//! `max_err_deg` is the error of the objective's own turns (docs/metrics.md#the-error-of-the-objectives-turns):
//! the left turn's with `turns = "left"`, the worse of both with `turns = "both"`, for every
//! registered mechanism; the trace's cheap form (`metrics::max_error_deg`) agrees with it; and a
//! record of a folder written before the column upgrades to it.

mod common;

use steerbench::experiment::records::RunRecord;
use steerbench::model::metrics::{self, Status};
use steerbench::model::{Configuration, Mechanism, Objective, ObjectiveSettings, Turns, Vehicle};

const POINTS: usize = 201;

/// The largest `|eps|` of a list of sweep points, computed here from the points themselves.
fn worst(points: &[steerbench::model::SweepPoint]) -> f64 {
    points.iter().map(|p| p.error_deg.abs()).fold(0.0, f64::max)
}

#[test]
fn max_err_deg_is_the_worse_of_the_turns_the_objective_covers() {
    let vehicle = Vehicle::default();
    let mut rng = common::rng(27);
    let mut right_worse = 0;
    for mechanism in Mechanism::all() {
        for configuration in Configuration::all_of(mechanism) {
            for _ in 0..40 {
                let Some(x) =
                    common::random_assembling_design(&mut rng, &vehicle, configuration, 0.02)
                else {
                    break;
                };
                for turns in [Turns::Left, Turns::Both] {
                    let settings = ObjectiveSettings {
                        turns,
                        sweep_points: POINTS,
                        ..ObjectiveSettings::default()
                    };
                    let objective = Objective::new(vehicle, &settings, configuration);
                    let m = metrics::evaluate(&objective, &x, POINTS);
                    // The two turns' own sweeps, independently of the metrics' summary.
                    let sweep = metrics::sweep(&objective, &x, POINTS);
                    let left = worst(&sweep.left);
                    let right = worst(&sweep.right);
                    assert_eq!(
                        m.max_err_left_deg, left,
                        "{mechanism} {configuration} {x:?}"
                    );
                    assert_eq!(
                        m.max_err_right_deg, right,
                        "{mechanism} {configuration} {x:?}"
                    );
                    let expected = match turns {
                        Turns::Left => left,
                        Turns::Both => left.max(right),
                    };
                    assert_eq!(
                        m.max_err_deg, expected,
                        "{mechanism} {configuration} {turns:?}"
                    );
                    // The trace's form, without the right-turn search under left turns.
                    let traced = metrics::max_error_deg(&objective, &x, POINTS);
                    assert!(
                        (traced - m.max_err_deg).abs() <= 1e-12 * m.max_err_deg.max(1.0),
                        "{mechanism} {configuration} {turns:?}: trace {traced} vs {}",
                        m.max_err_deg
                    );
                    if turns == Turns::Both && right > left && m.status != Status::Unassembled {
                        right_worse += 1;
                    }
                }
            }
        }
    }
    // The case that matters: designs whose right turn is the worse one, so that the old
    // left-only column would have understated them.
    assert!(
        right_worse > 10,
        "only {right_worse} designs worse on right turns"
    );
}

#[test]
fn an_old_record_upgrades_to_the_objective_turns_error() {
    let old = RunRecord {
        max_err_deg: 0.2,
        max_err_right_deg: 0.5,
        max_err_left_deg: None,
        ..RunRecord::default()
    };
    let mut both = old.clone();
    assert!(both.upgrade_turns(Turns::Both));
    assert_eq!((both.max_err_deg, both.max_err_left_deg), (0.5, Some(0.2)));
    // Idempotent: a record with the column is today's.
    assert!(!both.clone().upgrade_turns(Turns::Both));
    let mut left = old.clone();
    assert!(!left.upgrade_turns(Turns::Left));
    assert_eq!((left.max_err_deg, left.max_err_left_deg), (0.2, Some(0.2)));
    assert_eq!(left.left_err_deg(), 0.2);
    assert_eq!(old.left_err_deg(), 0.2);
}
