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

#[test]
fn a_both_turn_folder_from_before_the_column_reports_as_todays() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let manifest = common::small_manifest("turns", 3, 3, 2000, "").replace(
        "budget = 2000\n",
        "budget = 2000\n\n[objective]\nturns = \"both\"\nfixed = { e = 0.0 }\n",
    );
    std::fs::write(d.join("m.toml"), manifest).unwrap();
    common::ok(common::steerbench(
        d,
        &["run", "m.toml", "--out", "new", "--threads", "2"],
    ));
    // The same folder as an older steerbench wrote it: no max_err_left_deg, max_err_deg the left
    // turn's.
    let old = d.join("old");
    std::fs::create_dir(&old).unwrap();
    for file in [
        "manifest.toml",
        "provenance.toml",
        "trace.csv",
        "anytime.csv",
    ] {
        std::fs::copy(d.join("new").join(file), old.join(file)).unwrap();
    }
    let mut reader = csv::Reader::from_path(d.join("new/runs.csv")).unwrap();
    let headers = reader.headers().unwrap().clone();
    let at = |name: &str| headers.iter().position(|h| h == name).unwrap();
    let (left, both) = (at("max_err_left_deg"), at("max_err_deg"));
    let mut writer = csv::Writer::from_path(old.join("runs.csv")).unwrap();
    writer
        .write_record(
            headers
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != left)
                .map(|(_, h)| h),
        )
        .unwrap();
    let mut right_worse = 0;
    for record in reader.records() {
        let record = record.unwrap();
        right_worse += usize::from(record[left] != record[both]);
        let row: Vec<&str> = (0..record.len())
            .filter(|&i| i != left)
            .map(|i| if i == both { &record[left] } else { &record[i] })
            .collect();
        writer.write_record(row).unwrap();
    }
    writer.flush().unwrap();
    assert!(
        right_worse > 0,
        "no run is worse on right turns: the test would prove nothing"
    );
    common::ok(common::steerbench(d, &["report", "new"]));
    common::ok(common::steerbench(d, &["report", "old"]));
    // Every statistic is today's; the summary only adds the note on the traces.
    let read = |f: &str| std::fs::read_to_string(f).unwrap();
    let new_dir = d.join("new");
    let old_dir = d.join("old");
    assert_eq!(
        read(new_dir.join("stats.csv").to_str().unwrap()),
        read(old_dir.join("stats.csv").to_str().unwrap())
    );
    let (new_summary, old_summary) = (
        read(new_dir.join("summary.md").to_str().unwrap()),
        read(old_dir.join("summary.md").to_str().unwrap()),
    );
    let note = "Written before max_err_deg covered both turns: this folder.";
    assert!(!new_summary.contains(note));
    let kept: String = old_summary
        .lines()
        .filter(|l| !l.starts_with(note))
        .map(|l| format!("{l}\n"))
        .collect();
    assert!(old_summary.contains(note));
    assert_eq!(kept.replace("\n\n\n", "\n\n"), new_summary);
}
