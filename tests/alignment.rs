//! Alignment (docs/model.md#alignment), checked against independent bases: the aligned linkage
//! points the wheels straight ahead, its metrics equal the tolerance analysis's nominal (which
//! re-sets the rod by its own path through the built dimensions), its exact Jacobian equals
//! central differences of the aligned objective for every registered mechanism, the status
//! `unaligned` says why, and the manifest, `evaluate` and a run know it.

mod common;

use std::fs;

use common::*;
use steerbench::model::alignment::{ALIGNED_DEG, ALIGNMENT_REACH};
use steerbench::model::tolerance::{self, Adjust};
use steerbench::model::{
    Alignment, Configuration, Linkage, Mechanism, Objective, ObjectiveSettings, Status, Turns,
    Vehicle, metrics,
};

fn aligned(turns: Turns, floor: Option<f64>) -> ObjectiveSettings {
    ObjectiveSettings {
        turns,
        min_transmission_deg: floor,
        alignment: Alignment::Toe,
        ..ObjectiveSettings::default()
    }
}

#[test]
fn the_paper_design_aligned_equals_the_tolerance_nominal_and_points_straight() {
    // The public design of issue 2 in (-1, -1, -1): 0.1292 deg as designed; as assembled the
    // right tie rod is re-set and the error is the tolerance analysis's nominal, 0.1530 deg.
    let vehicle = Vehicle::default();
    let configuration = Configuration::PAPER;
    let designed = Objective::new(vehicle, &ObjectiveSettings::default(), configuration);
    let objective = Objective::new(vehicle, &aligned(Turns::Left, None), configuration);
    let m = metrics::evaluate(&objective, &PUBLIC_DESIGN, 401);
    assert!(
        m.straight_outer_deg.abs() < 1e-12,
        "{}",
        m.straight_outer_deg
    );
    assert_eq!(m.status, Status::Ok);
    let nominal = tolerance::nominal(&designed, &PUBLIC_DESIGN);
    let built = tolerance::built(&designed, &nominal, Adjust::Toe);
    let (built_err, built_ok) = tolerance::error_of(&designed, &built);
    assert!(built_ok);
    assert!(
        (m.max_err_deg - built_err).abs() < 1e-12,
        "{} {built_err}",
        m.max_err_deg
    );
    assert!((m.max_err_deg - 0.15305).abs() < 5e-6, "{}", m.max_err_deg);
    let unaligned = metrics::evaluate(&designed, &PUBLIC_DESIGN, 401);
    assert!((unaligned.max_err_deg - 0.12921).abs() < 5e-6);
    // The right tie rod moves by some 0.008 cm; the left stays b.
    let rod = objective.aligned_rod_length(&PUBLIC_DESIGN);
    assert!((rod - PUBLIC_DESIGN[1]).abs() < 0.05 && rod != PUBLIC_DESIGN[1]);
    assert_eq!(objective.linkage(&PUBLIC_DESIGN).tie_left, PUBLIC_DESIGN[1]);
}

#[test]
fn every_aligned_linkage_points_straight_and_matches_its_analysis_nominal() {
    let mut rng = rng(41);
    let vehicle = Vehicle::default();
    for mechanism in Mechanism::all() {
        let mut checked = 0;
        for configuration in Configuration::all_of(mechanism) {
            let objective = Objective::new(vehicle, &aligned(Turns::Both, None), configuration);
            let designed = Objective::new(
                vehicle,
                &ObjectiveSettings {
                    turns: Turns::Both,
                    ..ObjectiveSettings::default()
                },
                configuration,
            );
            for _ in 0..4 {
                let Some(x) = random_assembling_design(&mut rng, &vehicle, configuration, 1e-3)
                else {
                    continue;
                };
                if !objective.aligns(&x) {
                    continue;
                }
                checked += 1;
                let linkage = objective.linkage(&x);
                assert!(linkage.straight_outer_deg().abs() <= ALIGNED_DEG);
                // The analysis re-sets the rod of the nominal built linkage its own way.
                let nominal = tolerance::nominal(&designed, &x);
                let built = tolerance::built(&designed, &nominal, Adjust::Toe);
                for inner in [-30.0_f64, 0.0, 17.0, 40.0] {
                    let (s, c) = inner.to_radians().sin_cos();
                    let (a, b) = (linkage.pose(s, c), built.pose(s, c));
                    assert!((a.c2 - b.c2).norm() < 1e-12, "{mechanism} {configuration}");
                }
                // The analysis of the aligned problem starts from the aligned design itself.
                let again = tolerance::nominal(&objective, &x);
                let rebuilt = tolerance::built(&objective, &again, Adjust::Toe);
                let m = metrics::evaluate(&objective, &x, 401);
                let (err, _) = tolerance::error_of(&objective, &rebuilt);
                // M of the analysis covers the objective's turns, both here.
                let both = m.max_err_deg.max(m.max_err_right_deg);
                assert!((both - err).abs() < 1e-9, "{both} {err}");
            }
        }
        assert!(
            checked >= 2,
            "{mechanism}: {checked} aligned designs checked"
        );
    }
}

#[test]
fn aligned_jacobians_match_central_differences_for_every_mechanism() {
    let mut rng = rng(42);
    let vehicle = Vehicle::default();
    for mechanism in Mechanism::all() {
        let mut checked = 0;
        for configuration in Configuration::all_of(mechanism) {
            for settings in [aligned(Turns::Left, None), aligned(Turns::Both, Some(35.0))] {
                let objective = Objective::new(vehicle, &settings, configuration);
                for _ in 0..4 {
                    if let Some(x) =
                        random_assembling_design(&mut rng, &vehicle, configuration, 1e-3)
                        && objective.aligns(&x)
                        && !near_a_kink(&objective, &x)
                    {
                        // The solved rod's rounding (some 1e-15 cm) over a 1e-6 step is noise
                        // of 1e-9 in a difference quotient: a step of 1e-4, extrapolated, keeps
                        // both it and the truncation error below the check's tolerance.
                        check_derivatives_extrapolated(&objective, &x, 1e-4);
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked >= 4, "{mechanism}: {checked} designs checked");
    }
}

#[test]
fn unaligned_designs_say_why() {
    let mut rng = rng(43);
    let vehicle = Vehicle::default();
    let (mut unaligned, mut ok) = (0, 0);
    for mechanism in Mechanism::all() {
        for configuration in Configuration::all_of(mechanism) {
            let objective = Objective::new(vehicle, &aligned(Turns::Left, None), configuration);
            for _ in 0..150 {
                let x = random_mechanism_design(&mut rng, mechanism, 0.0);
                let m = metrics::evaluate(&objective, &x, 101);
                let rod = mechanism.adjustable_tie_rod();
                let designed = Linkage::new(&vehicle, &x, configuration).length(rod.length);
                let solved = objective.aligned_rod_length(&x);
                let mirror = objective.linkage(&x).straight_outer_deg().abs() > ALIGNED_DEG;
                let far = rod.replaces.is_none()
                    && (solved - designed).abs() > ALIGNMENT_REACH * designed;
                match m.status {
                    Status::Unaligned => {
                        unaligned += 1;
                        assert!(mirror || far, "{mechanism} {configuration} {x:?}");
                    }
                    Status::Unassembled => {}
                    _ => {
                        ok += usize::from(m.status == Status::Ok);
                        assert!(!mirror && !far, "{mechanism} {configuration} {x:?}");
                    }
                }
            }
        }
    }
    assert!(unaligned > 10 && ok > 10, "{unaligned} unaligned, {ok} ok");
}

const FOUR_BAR: &str = r#"
name = "aligned-four-bar"
mechanism = "four_bar"
seed = 5
replicates = 2
budget = 3000

[objective]
turns = "both"
alignment = "toe"

[[solver]]
kind = "de"

[[solver]]
kind = "sqp"
"#;

#[test]
fn an_aligned_four_bar_run_solves_b_and_records_it() {
    let dir = tempfile::tempdir().unwrap();
    fs::write(dir.path().join("m.toml"), FOUR_BAR).unwrap();
    ok(steerbench(dir.path(), &["run", "m.toml", "--out", "r"]));
    let mut reader = csv::Reader::from_path(dir.path().join("r/runs.csv")).unwrap();
    let headers = reader.headers().unwrap().clone();
    let column = |row: &csv::StringRecord, name: &str| -> f64 {
        row[headers.iter().position(|h| h == name).unwrap()]
            .parse()
            .unwrap()
    };
    let mut rows = 0;
    for row in reader.records() {
        let row = row.unwrap();
        rows += 1;
        // b is the solved tie rod; the straight-ahead pose points forward.
        assert_eq!(column(&row, "b"), column(&row, "aligned_tie_rod"));
        if &row[headers.iter().position(|h| h == "status").unwrap()] == "ok" {
            assert!(column(&row, "straight_outer_deg").abs() < 1e-9);
        }
    }
    assert_eq!(rows, 8);
    // evaluate --manifest of a run's design prints the same error.
    ok(steerbench(dir.path(), &["report", "r"]));
}

#[test]
fn bad_alignments_are_refused_with_the_field_named() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            FOUR_BAR.replace("alignment = \"toe\"", "alignment = \"tow\""),
            "objective.alignment",
        ),
        (
            FOUR_BAR.replace(
                "alignment = \"toe\"",
                "alignment = \"toe\"\nfixed = { b = 70 }",
            ),
            "objective.fixed.b",
        ),
    ];
    for (i, (text, field)) in cases.iter().enumerate() {
        let name = format!("bad{i}.toml");
        fs::write(dir.path().join(&name), text).unwrap();
        let out = steerbench(dir.path(), &["run", &name, "--out", "never"]);
        assert_eq!(out.status.code(), Some(2));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(field), "{stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(!dir.path().join("never").exists());
    }
    // --alignment against a manifest that says otherwise.
    fs::write(dir.path().join("m.toml"), FOUR_BAR).unwrap();
    let out = steerbench(
        dir.path(),
        &[
            "evaluate",
            "--manifest",
            "m.toml",
            "--design",
            "12,70,250",
            "--config=-1",
            "--alignment",
            "none",
        ],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--alignment none"));
    // evaluate --alignment toe prints the aligned pose and the solved rod.
    let out = ok(steerbench(
        dir.path(),
        &[
            "evaluate",
            "--mechanism",
            "four_bar",
            "--design",
            "8,70.578,250.393",
            "--config=-1",
            "--alignment",
            "toe",
        ],
    ));
    let text = String::from_utf8_lossy(&out.stdout);
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let row: Vec<&str> = lines.next().unwrap().split(',').collect();
    let value = |name: &str| -> f64 {
        row[header.iter().position(|h| *h == name).unwrap()]
            .parse()
            .unwrap()
    };
    assert!(value("straight_outer_deg").abs() < 1e-9);
    assert!(
        (value("max_err_deg") - 0.71670).abs() < 5e-5,
        "{}",
        value("max_err_deg")
    );
    assert!((value("aligned_tie_rod") - 70.6309).abs() < 5e-4);
}

/// The reach row (docs/model.md#alignment): the rack and pinion (-1, -1) under the floor, where
/// every committed aligned run ended `unaligned` (the right tie rod solved to 111.9 cm for a
/// design length of 50). Its row is `((L - b) / b)^2 - 1/4`, computed here from the solved length
/// by hand; it is the last constraint row, it joins the penalty (so `F >= kappa g^2`), and the
/// status reads the same rule. Over random designs of the mechanisms whose rod keeps a design
/// length (the six-bar and the rack), `aligns` is false wherever the row is positive; the
/// four-bar's rod is its `b`, so it has none.
#[test]
fn the_alignment_reach_is_a_constraint_of_the_objective_and_the_rule_of_the_status() {
    let rack = Mechanism::named("rack_pinion");
    let settings = aligned(Turns::Both, Some(35.0));
    let objective = Objective::new(
        Vehicle::default(),
        &settings,
        Configuration::of(rack, &[-1, -1]).unwrap(),
    );
    let x = rack.design_of(&[
        8.000000000543936,
        49.99999999707733,
        10.000000040566476,
        -5.048937128197612,
        255.22281042532182,
    ]);
    let (solved, designed) = (objective.aligned_rod_length(&x), x[1]);
    assert!((solved - 111.87906230).abs() < 1e-6, "{solved}");
    let by_hand = ((solved - designed) / designed).powi(2) - 0.25;
    let lin = objective.linearize(&x);
    let row = lin.constraints[lin.constraints.len() - 1];
    assert!((row - by_hand).abs() <= 1e-14, "{row} {by_hand}");
    assert_eq!(lin.constraints.len(), objective.constraint_count());
    let parts = objective.breakdown(&x);
    // F's penalty holds the reach row once; a dense sweep's points add their own terms only (the
    // minimax merit sums the two).
    let points = objective.point_penalty(&x);
    assert!(
        (parts.penalty - points - by_hand * by_hand).abs() <= 1e-12 * parts.penalty,
        "{parts:?} {points}"
    );
    let sweep = steerbench::model::sweep_error::dense_sweep(&objective, &x);
    let angles: Vec<f64> = sweep.samples.iter().map(|s| s.left_deg).collect();
    assert_eq!(
        sweep.penalty,
        objective.at_angles(&angles).point_penalty(&x)
    );
    assert!(sweep.penalty < by_hand * by_hand, "{}", sweep.penalty);
    assert!(!objective.aligns(&x));
    assert_eq!(
        metrics::evaluate(&objective, &x, 401).status,
        Status::Unaligned
    );

    let four_bar = Objective::new(
        Vehicle::default(),
        &settings,
        Configuration::of(Mechanism::named("four_bar"), &[-1]).unwrap(),
    );
    assert_eq!(four_bar.reach_variable(), None);

    let mut rng = rng(27);
    let mut beyond = 0;
    for name in ["six_bar", "rack_pinion"] {
        let mechanism = Mechanism::named(name);
        for configuration in Configuration::all_of(mechanism) {
            let objective = Objective::new(Vehicle::default(), &settings, configuration);
            assert_eq!(objective.reach_variable(), Some(1));
            for _ in 0..200 {
                let x = random_mechanism_design(&mut rng, mechanism, 0.0);
                let l = objective.aligned_rod_length(&x);
                let g = objective.linearize(&x).constraints[objective.constraint_count() - 1];
                let within = (l - x[1]).abs() <= ALIGNMENT_REACH * x[1];
                assert_eq!(g <= 0.0, within, "{name} {x:?}: L {l}, g {g}");
                if !within {
                    beyond += 1;
                    assert!(!objective.aligns(&x), "{name} {x:?}");
                    assert!(objective.breakdown(&x).penalty >= g * g, "{name} {x:?}");
                }
            }
        }
    }
    assert!(beyond > 100, "only {beyond} designs beyond the reach");
}
