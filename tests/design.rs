//! `steerbench design` end to end: a vehicle twice and one half the paper's size, the design
//! sheet with the dimensions in the designer's unit and its recommendation, the manifest that
//! reproduces every design with `steerbench run`, and bad input refused with nothing written.

mod common;

use std::fs;

use common::*;

fn design(dir: &std::path::Path, out: &str, track: &str, wheelbase: &str) -> String {
    ok(steerbench(
        dir,
        &[
            "design",
            "--track",
            track,
            "--wheelbase",
            wheelbase,
            "--mechanism",
            "four_bar,six_bar",
            "--floor",
            "0",
            "--seeds",
            "2",
            "--budget",
            "3000",
            "--tolerance",
            "none",
            "--threads",
            "2",
            "--out",
            out,
        ],
    ));
    fs::read_to_string(dir.join(out).join("design.md")).unwrap()
}

#[test]
fn a_vehicle_twice_and_half_the_papers_gets_a_sheet_that_its_manifest_reproduces() {
    let dir = tempfile::tempdir().unwrap();
    for (out, track, wheelbase, unit) in [
        ("big", "1.52m", "2.8m", "m"),
        ("small", "38cm", "70cm", "cm"),
    ] {
        let sheet = design(dir.path(), out, track, wheelbase);
        assert!(sheet.contains("## Recommendation"), "{sheet}");
        assert!(
            sheet.contains("## four_bar") && sheet.contains("## six_bar"),
            "{sheet}"
        );
        assert!(sheet.contains(&format!(" {unit} |")), "{sheet}");
        assert!(sheet.contains("alignment `toe`"), "{sheet}");
        // Per mechanism its best design drawn at full lock both ways, and its error curves.
        for mechanism in ["four_bar", "six_bar"] {
            for figure in ["linkage", "error", "delta"] {
                let file = format!("{mechanism}-{figure}.svg");
                assert!(sheet.contains(&format!("]({file})")), "{file} in {sheet}");
                let svg = fs::read_to_string(dir.path().join(out).join(&file)).unwrap();
                assert!(svg.starts_with("<svg"), "{file}");
            }
        }
        // The manifest beside it scales the vehicle and reproduces the runs bit for bit.
        let manifest = fs::read_to_string(dir.path().join(out).join("manifest.toml")).unwrap();
        assert!(manifest.contains("alignment = \"toe\""), "{manifest}");
        let again = format!("{out}-again");
        ok(steerbench(
            dir.path(),
            &[
                "run",
                &format!("{out}/manifest.toml"),
                "--out",
                &again,
                "--threads",
                "1",
            ],
        ));
        assert_eq!(
            results(&dir.path().join(out).join("runs")).0,
            results(&dir.path().join(&again)).0
        );
    }
    // The big vehicle's bounds are twice the paper's: its designs' arms may exceed 20 cm.
    let m = steerbench::experiment::manifest::load(&dir.path().join("big/manifest.toml")).unwrap();
    let b = m.bounds_of(steerbench::model::Mechanism::PAPER);
    assert_eq!((b.lower[0], b.upper[0]), (16.0, 40.0));
}

#[test]
fn the_sheet_says_how_the_design_holds_when_built() {
    let dir = tempfile::tempdir().unwrap();
    ok(steerbench(
        dir.path(),
        &[
            "design",
            "--track",
            "1.5m",
            "--kingpin-offset",
            "5cm",
            "--wheelbase",
            "2.6m",
            "--mechanism",
            "four_bar",
            "--seeds",
            "1",
            "--budget",
            "2000",
            "--threads",
            "2",
        ],
    ));
    let sheet = fs::read_to_string(dir.path().join("design/design.md")).unwrap();
    for row in [
        "| worst case found |",
        "| first-order bound |",
        "| 95th percentile |",
    ] {
        assert!(sheet.contains(row), "{row} in {sheet}");
    }
    assert!(sheet.contains("Most sensitive to: `"), "{sheet}");
    // The kingpins stand 150 - 2 x 5 cm apart.
    let m =
        steerbench::experiment::manifest::load(&dir.path().join("design/manifest.toml")).unwrap();
    assert_eq!(m.vehicle.track, 140.0);
    assert_eq!(m.tolerance.map(|t| (t.length, t.angle)), Some((0.05, 0.1)));
}

#[test]
fn bad_design_requests_are_refused_with_nothing_written() {
    let dir = tempfile::tempdir().unwrap();
    for (args, says) in [
        (vec!["--track", "tall", "--wheelbase", "2.6m"], "--track"),
        (vec!["--track", "1.5m", "--wheelbase", "-2m"], "--wheelbase"),
        (
            vec![
                "--track",
                "1.5m",
                "--wheelbase",
                "2.6m",
                "--mechanism",
                "cart",
            ],
            "--mechanism",
        ),
        (
            vec!["--track", "1.5m", "--wheelbase", "2.6m", "--floor", "95"],
            "--floor",
        ),
        (
            vec![
                "--track",
                "1.5m",
                "--wheelbase",
                "2.6m",
                "--kingpin-offset",
                "75cm",
            ],
            "--kingpin-offset",
        ),
        (
            vec![
                "--track",
                "1.5m",
                "--wheelbase",
                "2.6m",
                "--tolerance",
                "0.05",
            ],
            "--tolerance",
        ),
    ] {
        let mut all = vec!["design", "--out", "d"];
        all.extend(args);
        let out = steerbench(dir.path(), &all);
        assert_eq!(out.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&out.stderr).contains(says));
        assert!(!dir.path().join("d").exists());
    }
    // An earlier design is kept unless --force.
    design(dir.path(), "d", "76cm", "140cm");
    let before = fs::read(dir.path().join("d/design.md")).unwrap();
    let again = steerbench(
        dir.path(),
        &[
            "design",
            "--track",
            "76cm",
            "--wheelbase",
            "140cm",
            "--out",
            "d",
        ],
    );
    assert_eq!(again.status.code(), Some(2));
    assert_eq!(fs::read(dir.path().join("d/design.md")).unwrap(), before);
}
