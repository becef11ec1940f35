//! The `steerbench` binary as users and scripts drive it (docs/results-folder.md), through one helper.

mod common;

use std::process::Output;

use common::steerbench;

fn stdout(output: &Output) -> String {
    String::from_utf8(output.stdout.clone()).unwrap()
}

fn stderr(output: &Output) -> String {
    String::from_utf8(output.stderr.clone()).unwrap()
}

/// The header and the one row of `evaluate`, as (column, value) pairs.
fn evaluate_row(output: &Output) -> Vec<(String, String)> {
    assert!(output.status.success(), "{}", stderr(output));
    let text = stdout(output);
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let row: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    assert!(lines.next().is_none(), "exactly one row");
    assert_eq!(header.len(), row.len());
    header.into_iter().zip(row).collect()
}

fn field<'a>(row: &'a [(String, String)], name: &str) -> &'a str {
    &row.iter()
        .find(|(k, _)| k == name)
        .unwrap_or_else(|| panic!("no column {name}"))
        .1
}

const PUBLIC: &str = "8,46.2289,11.99238,12.65971,13,296.04301";

#[test]
fn evaluate_prints_the_contract_columns_for_the_public_design() {
    let dir = tempfile::tempdir().unwrap();
    let output = steerbench(
        dir.path(),
        &["evaluate", "--design", PUBLIC, "--config", "-1,-1,-1"],
    );
    let row = evaluate_row(&output);
    let columns: Vec<&str> = row.iter().map(|(k, _)| k.as_str()).collect();
    assert_eq!(
        &columns[..10],
        [
            "objective",
            "penalty",
            "max_err_deg",
            "rms_err_deg",
            "worst_inner_deg",
            "max_err_left_deg",
            "max_err_right_deg",
            "min_transmission_deg",
            "assembles",
            "status"
        ]
    );
    let objective: f64 = field(&row, "objective").parse().unwrap();
    assert!((objective - 3.5879e-05).abs() < 1e-9);
    let max_err: f64 = field(&row, "max_err_deg").parse().unwrap();
    assert!((max_err - 0.1292).abs() < 1e-3);
    assert_eq!(field(&row, "worst_inner_deg").parse::<f64>().unwrap(), 40.0);
    assert_eq!(field(&row, "assembles"), "true");
    assert_eq!(field(&row, "status"), "ok");
    // The equals-sign spellings parse the same, negative numbers included.
    let again = steerbench(
        dir.path(),
        &[
            "evaluate",
            &format!("--design={PUBLIC}"),
            "--config=-1,-1,-1",
        ],
    );
    assert_eq!(stdout(&again), stdout(&output));
    let negative = steerbench(
        dir.path(),
        &[
            "evaluate",
            "--design=8,46,12,12.6,-13,296",
            "--config",
            "-1,+1,-1",
        ],
    );
    assert!(negative.status.success(), "{}", stderr(&negative));
}

#[test]
fn evaluate_rejects_bad_designs_with_one_line_and_status_2() {
    let dir = tempfile::tempdir().unwrap();
    for (design, config, needle) in [
        (
            "8,46,12,12,13",
            "-1,-1,-1",
            "expected 6 numbers a,b,c,d,e,beta, got 5",
        ),
        ("8,46,12,12,13,296,1", "-1,-1,-1", "expected 6 numbers"),
        ("8,46,twelve,12,13,296", "-1,-1,-1", "c = \"twelve\""),
        ("8,46,12,NaN,13,296", "-1,-1,-1", "d = NaN"),
        ("8,46,12,12,inf,296", "-1,-1,-1", "e = inf"),
        (PUBLIC, "-1,0,-1", "\"0\""),
        (PUBLIC, "-1,-1", "expected 3 entries t1,t2,t3 for six_bar"),
        (PUBLIC, "-1,2,-1", "\"2\""),
        // A length that is no length: the linkage does not exist.
        (
            "-8,46.2289,12,12,13,296",
            "-1,-1,-1",
            "a = -8 must be positive",
        ),
        (
            "0,46.2289,12,12,13,296",
            "-1,-1,-1",
            "a = 0 must be positive",
        ),
        (
            "8,46.2289,12,-1,13,296",
            "-1,-1,-1",
            "d = -1 must be positive",
        ),
    ] {
        let output = steerbench(
            dir.path(),
            &["evaluate", "--design", design, "--config", config],
        );
        assert_eq!(output.status.code(), Some(2), "{design} {config}");
        let message = stderr(&output);
        assert_eq!(message.lines().count(), 1, "{message}");
        assert!(message.starts_with("steerbench: "), "{message}");
        assert!(message.contains(needle), "{message} lacks {needle}");
        assert!(stdout(&output).is_empty());
    }
    // A mechanism's own arity and signs.
    for (mechanism, design, config, needle) in [
        (
            "four_bar",
            "12,70,250,1",
            "-1",
            "expected 3 numbers a,b,beta, got 4",
        ),
        (
            "four_bar",
            "12,70,250",
            "-1,-1",
            "expected 1 entry t1 for four_bar",
        ),
        (
            "rack_pinion",
            "12,30,40,250",
            "-1,1",
            "expected 5 numbers a,b,r,h,beta",
        ),
        (
            "rack_pinion",
            "12,30,40,-10,250",
            "1",
            "expected 2 entries t1,t2",
        ),
        (
            "five_bar",
            "12,30,250",
            "1",
            "\"five_bar\" is not a mechanism",
        ),
    ] {
        let output = steerbench(
            dir.path(),
            &[
                "evaluate",
                "--mechanism",
                mechanism,
                "--design",
                design,
                "--config",
                config,
            ],
        );
        assert_eq!(output.status.code(), Some(2), "{mechanism} {design}");
        let message = stderr(&output);
        assert!(message.contains(needle), "{message} lacks {needle}");
        assert!(stdout(&output).is_empty());
    }
}

/// The bounds are the search box, not physics: a design outside them, or one that moves a
/// variable the manifest fixes, is evaluated with a note on stderr (exit 0).
#[test]
fn evaluate_takes_a_design_outside_the_bounds_with_a_note() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("m.toml"),
        "name = \"m\"\n[objective]\nfixed = { e = 0 }\n[bounds]\nlower = [9, 20, 5, 5, -13, \
         225]\n[[solver]]\nkind = \"ga\"\n",
    )
    .unwrap();
    for (design, manifest, needle) in [
        (
            "9,46.2289,11.99238,12.65971,13,296.04301",
            Some("m.toml"),
            "e = 13 but the manifest fixes e = 0",
        ),
        (
            "8,46.2289,11.99238,12.65971,0,296.04301",
            Some("m.toml"),
            "a = 8.0 lies outside its bounds [9, 20]",
        ),
        (
            "1e308,46.2289,12,12,13,296",
            None,
            "a = 1e308 lies outside its bounds [8, 20]",
        ),
        ("8,46.2289,12,12,13,316", None, "beta = 316.0 lies outside"),
    ] {
        let mut args = vec!["evaluate", "--design", design];
        if let Some(m) = manifest {
            args.extend(["--manifest", m]);
        }
        let output = steerbench(dir.path(), &args);
        assert!(output.status.success(), "{design}: {}", stderr(&output));
        let message = stderr(&output);
        assert_eq!(message.lines().count(), 1, "{message}");
        assert!(message.contains(needle), "{message} lacks {needle}");
        assert_eq!(stdout(&output).lines().count(), 2, "{}", stdout(&output));
    }
    let inside = steerbench(
        dir.path(),
        &[
            "evaluate",
            "--design",
            "9,46.2289,11.99238,12.65971,0,296.04301",
            "--manifest",
            "m.toml",
        ],
    );
    assert!(inside.status.success(), "{}", stderr(&inside));
    assert!(stderr(&inside).is_empty(), "{}", stderr(&inside));
}

#[test]
fn zero_threads_are_refused_and_more_than_the_cores_warned_about() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("m.toml"),
        "name = \"m\"\nreplicates = 1\nbudget = 50\n[[solver]]\nkind = \"ga\"\n",
    )
    .unwrap();
    let output = steerbench(
        dir.path(),
        &["run", "m.toml", "--out", "r", "--threads", "0"],
    );
    assert_eq!(output.status.code(), Some(2));
    assert!(
        stderr(&output).contains("--threads: 0 must be at least 1"),
        "{}",
        stderr(&output)
    );
    assert!(!dir.path().join("r").exists());
    let output = steerbench(
        dir.path(),
        &["run", "m.toml", "--out", "r", "--threads", "64"],
    );
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(
        stderr(&output).contains("warning: --threads 64 is more than the"),
        "{}",
        stderr(&output)
    );
    assert!(dir.path().join("r/runs.csv").exists());
    let help = stdout(&steerbench(dir.path(), &["run", "--help"]));
    assert!(help.contains("[default: one per core]"), "{help}");
    assert!(!help.contains("[default: 0]"), "{help}");
}

/// A reader that closes the pipe at once (`| head -c 0`): no panic, exit 0, nothing on stderr.
#[test]
fn a_closed_stdout_ends_the_output_quietly() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("m.toml"),
        "name = \"m\"\nreplicates = 1\nbudget = 50\nconfigurations = [[-1, -1, -1]]\n\
         [[solver]]\nkind = \"ga\"\n[[solver]]\nkind = \"nelder_mead\"\n",
    )
    .unwrap();
    let closed = |args: &[&str]| {
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_steerbench"))
            .args(args)
            .current_dir(dir.path())
            .env("RUST_BACKTRACE", "1")
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take()); // the read end closed before the binary writes
        child.wait_with_output().unwrap()
    };
    for args in [
        &["evaluate", "--design", PUBLIC][..],
        &["run", "m.toml", "--out", "r"][..],
        &["report", "r"][..],
        &["compare", "r", "--solvers", "ga,nelder_mead"][..],
    ] {
        let output = closed(args);
        assert_eq!(
            output.status.code(),
            Some(0),
            "{args:?}: {}",
            stderr(&output)
        );
        assert!(stderr(&output).is_empty(), "{args:?}: {}", stderr(&output));
    }
    assert!(dir.path().join("r/runs.csv").exists());
    assert!(dir.path().join("r/summary.md").exists());
}

#[test]
fn evaluate_takes_vehicle_and_objective_from_a_manifest() {
    let dir = tempfile::tempdir().unwrap();
    let manifest = dir.path().join("m.toml");
    std::fs::write(
        &manifest,
        "name = \"m\"\n[objective]\nprecision_points = 11\n[[solver]]\nkind = \"ga\"\n",
    )
    .unwrap();
    let output = steerbench(
        dir.path(),
        &["evaluate", "--design", PUBLIC, "--manifest", "m.toml"],
    );
    let objective: f64 = field(&evaluate_row(&output), "objective").parse().unwrap();
    // Eleven of the 21 default precision points, so a smaller sum.
    assert!(objective > 0.0 && objective < 3.5e-05, "{objective}");

    std::fs::write(
        &manifest,
        "name = \"m\"\n[vehicle]\ntrack = -76\n[[solver]]\nkind = \"ga\"\n",
    )
    .unwrap();
    let output = steerbench(
        dir.path(),
        &["evaluate", "--design", PUBLIC, "--manifest", "m.toml"],
    );
    assert_eq!(output.status.code(), Some(2));
    let message = stderr(&output);
    assert!(
        message.contains("m.toml:3:9") && message.contains("vehicle.track"),
        "{message}"
    );
}
