//! The report on hand-made results folders: the numbers it should show, byte-identical
//! regeneration, and degenerate folders (one solver, one replicate, all runs unassembled, no runs).

use std::fs;
use std::path::Path;

use steerbench::experiment::records::{RunRecord, TraceRecord, write_atomic};
use steerbench::model::Status;
use steerbench::report::{compare, report};

/// A good design of configuration (-1, -1, -1) on the paper's vehicle (max error about 0.368 deg),
/// found by a pattern search while writing these tests.
const GOOD: [f64; 6] = [
    11.121906313808728,
    43.555112754160675,
    12.383770828926595,
    16.751530780780605,
    -2.730654224580066,
    297.1311464881247,
];

/// The max error of [`GOOD`] on the 401-point sweep.
const GOOD_ERROR: f64 = 0.3681539066348023;

const MANIFEST: &str = r#"name = "handmade"
description = "Hand-made results for the report tests"
seed = 1
replicates = 4
configurations = [[-1, -1, -1], [1, -1, -1]]
budget = 1000

[[solver]]
name = "alpha"
kind = "ga"

[[solver]]
name = "beta"
kind = "nelder_mead"

[[solver]]
name = "gamma"
kind = "pso"
"#;

/// A run row; every run of a replicate shares its seed (the paired design).
fn run(solver: &str, t: [i8; 3], replicate: u64, error: f64, status: Status) -> RunRecord {
    RunRecord {
        solver: solver.into(),
        t1: t[0],
        t2: t[1],
        t3: t[2],
        replicate,
        seed: 100 + replicate + if t[0] > 0 { 50 } else { 0 },
        evaluations: 1000,
        wall_ms: 1.0,
        objective: error * error * 1e-3,
        max_err_deg: error,
        rms_err_deg: error / 2.0,
        max_err_right_deg: error * 3.0,
        min_transmission_deg: 45.0,
        assembles: status != Status::Unassembled,
        a: GOOD[0],
        b: GOOD[1],
        c: GOOD[2],
        d: GOOD[3],
        e: GOOD[4],
        beta: GOOD[5],
        status,
        run: 0,
        kind: "ga".into(),
        stop: "budget".into(),
        penalty: 0.0,
        worst_inner_deg: 40.0,
        rms_err_right_deg: error,
        right_reach_deg: 40.0,
        right_locks: false,
        min_transmission_right_deg: 40.0,
        straight_outer_deg: 0.0,
        objective_kind: "least_squares".into(),
        minimax_gap_deg: None,
        minimax_active_extrema: None,
    }
}

/// Trace rows of a run with final error `f`: errors `10, 2f, f, f` at evaluations 1, 10, 100,
/// 1000, so the hitting time of a target `tau` is 10 if `2f <= tau`, else 100 if `f <= tau`.
fn trace(r: &RunRecord) -> Vec<TraceRecord> {
    let f = r.max_err_deg;
    [(1, 10.0), (10, 2.0 * f), (100, f), (1000, f)]
        .into_iter()
        .map(|(evaluations, error)| TraceRecord {
            solver: r.solver.clone(),
            t1: r.t1,
            t2: r.t2,
            t3: r.t3,
            replicate: r.replicate,
            evaluations,
            objective: error * error * 1e-3,
            max_err_deg: error,
            run: r.run,
        })
        .collect()
}

fn write_folder(dir: &Path, manifest: &str, mut runs: Vec<RunRecord>) {
    fs::create_dir_all(dir).unwrap();
    fs::write(dir.join("manifest.toml"), manifest).unwrap();
    for (i, r) in runs.iter_mut().enumerate() {
        r.run = i;
    }
    let traces: Vec<TraceRecord> = runs.iter().flat_map(trace).collect();
    write_atomic(&dir.join("runs.csv"), &runs).unwrap();
    write_atomic(&dir.join("trace.csv"), &traces).unwrap();
}

/// Configuration (-1, -1, -1): alpha errors 0.368, 0.4, 0.6, 0.95 (all ok); beta 1.2, 0.8 (ok),
/// 0.2 (flipped), 5.0 (unassembled); gamma 0.5 four times. Configuration (1, -1, -1): one
/// replicate of alpha and beta, tied at 0.7.
fn handmade(dir: &Path) {
    let paper = [-1, -1, -1];
    let other = [1, -1, -1];
    let mut runs = Vec::new();
    for (k, e) in [GOOD_ERROR, 0.4, 0.6, 0.95].into_iter().enumerate() {
        runs.push(run("alpha", paper, k as u64, e, Status::Ok));
    }
    let beta = [
        (1.2, Status::Ok),
        (0.8, Status::Ok),
        (0.2, Status::Flipped),
        (5.0, Status::Unassembled),
    ];
    for (k, (e, s)) in beta.into_iter().enumerate() {
        runs.push(run("beta", paper, k as u64, e, s));
    }
    for k in 0..4 {
        runs.push(run("gamma", paper, k, 0.5, Status::Ok));
    }
    runs.push(run("alpha", other, 0, 0.7, Status::Ok));
    runs.push(run("beta", other, 0, 0.7, Status::Ok));
    write_folder(dir, MANIFEST, runs);
}

/// The markdown table row that starts with `| first | second |`.
fn row<'a>(summary: &'a str, first: &str, second: &str) -> Vec<&'a str> {
    let prefix = format!("| {first} | {second} |");
    let line = summary
        .lines()
        .find(|l| l.starts_with(&prefix))
        .unwrap_or_else(|| panic!("no row {prefix} in\n{summary}"));
    line.trim_matches('|').split(" | ").map(str::trim).collect()
}

#[test]
fn summary_holds_the_expected_numbers_and_names_its_methods() {
    let tmp = tempfile::tempdir().unwrap();
    handmade(tmp.path());
    let files = report(tmp.path()).unwrap();
    let md = fs::read_to_string(tmp.path().join("summary.md")).unwrap();
    let tex = fs::read_to_string(tmp.path().join("summary.tex")).unwrap();
    for text in [&md, &tex] {
        assert!(text.contains("Wilcoxon signed-rank"));
        assert!(text.contains("Mann–Whitney U") || text.contains("Mann--Whitney U"));
        assert!(text.contains("Holm"));
        assert!(text.contains("A12"));
    }
    assert!(tex.contains("\\toprule") && tex.contains("\\bottomrule"));
    // Order statistics of alpha on (-1,-1,-1): errors 0.368, 0.4, 0.6, 0.95; median 0.5,
    // type-7 quartiles 0.392 and 0.6875 (IQR 0.295).
    let alpha = row(&md, "alpha", "4");
    assert_eq!(&alpha[2..5], ["4", "0", "0"]);
    assert_eq!(alpha[9], "0.5000");
    assert_eq!(alpha[11], "0.295");
    assert_eq!(alpha[12], "0.3682");
    assert_eq!(alpha[13], "0.9500");
    let beta = row(&md, "beta", "4");
    assert_eq!(&beta[2..5], ["2", "1", "1"]);
    // Successes and ERT: targets 0.9, 0.5, 0.1 and the best error 0.368 (see `trace`).
    // alpha at 0.9: hits at 10, 10, 100 and one failure: ERT (10 + 10 + 100 + 1000) / 3 = 373;
    // at 0.5: (100 + 100 + 1000 + 1000) / 2 = 1100; at 0.1: none; at best: (100 + 3000) / 1.
    assert_eq!(
        row(&md, "alpha", "3/4"),
        [
            "alpha", "3/4", "2/4", "0/4", "1/4", "373", "1100", "∞", "3100"
        ]
    );
    // beta at 0.9: only replicate 1 (0.8, ok) succeeds, at 100; the flipped 0.2 never does.
    assert_eq!(
        row(&md, "beta", "1/4"),
        ["beta", "1/4", "0/4", "0/4", "0/4", "3100", "∞", "∞", "∞"]
    );
    assert_eq!(
        row(&md, "gamma", "4/4"),
        ["gamma", "4/4", "4/4", "0/4", "0/4", "100", "100", "∞", "∞"]
    );
    // Pairwise on (-1,-1,-1), failed runs scored 1000 + error. alpha vs beta: all four paired
    // differences negative, V = 0, exact p = 2/16 = 0.125; U = 1, asymptotic p = 0.0606 (scipy
    // 1.17 mannwhitneyu, asymptotic, continuity); Holm over the three pairs: Wilcoxon
    // [0.125, 1, 0.125] -> [0.375, 1, 0.375]; Mann–Whitney [0.0606, 1, 0.02107] ->
    // [0.121, 1, 0.0632]. A12 = 15/16.
    let ab = row(&md, "alpha", "beta");
    assert_eq!(
        &ab[6..],
        [
            "4", "0", "-1.64", "0.125", "0.375", "1", "0.0606", "0.121", "0.938", "large"
        ]
    );
    // alpha vs gamma: |d| tied at 0.1, V = 5.5, z = 0 after continuity, p = 1; A12 = 0.5.
    let ag = row(&md, "alpha", "gamma");
    assert_eq!(
        &ag[6..],
        [
            "4",
            "5.5",
            "0",
            "1.00",
            "1.00",
            "8",
            "1.00",
            "1.00",
            "0.500",
            "negligible"
        ]
    );
    // beta vs gamma: V = 1 + 2 + 3 + 4 = 10, U = 16, p = 0.02107 -> Holm 0.0632; A12 = 0.
    let bg = row(&md, "beta", "gamma");
    assert_eq!(
        &bg[6..],
        [
            "4", "10", "1.64", "0.125", "0.375", "16", "0.0211", "0.0632", "0", "large"
        ]
    );
    // (1,-1,-1): one tied pair: no nonzero difference, all ties: p = 1.
    let tied = md
        .split("## Configuration t = (1, -1, -1)")
        .nth(1)
        .expect("second configuration");
    let pair = row(tied, "alpha", "beta");
    assert_eq!(
        &pair[6..],
        [
            "0",
            "0",
            "0",
            "1.00",
            "1.00",
            "0.5",
            "1.00",
            "1.00",
            "0.500",
            "negligible"
        ]
    );
    // Best design of (-1,-1,-1): alpha replicate 0, its error recomputed from the design.
    let best = row(&md, "(-1, -1, -1)", "alpha");
    assert_eq!(best[2], "0");
    assert_eq!(best[10], "0.3682");
    assert_eq!(best[16], "ok");
    for name in [
        "convergence-m1m1m1.svg",
        "ecdf-m1m1m1.svg",
        "convergence-p1m1m1.svg",
        "ecdf-p1m1m1.svg",
        "error.svg",
        "delta.svg",
        "linkage.svg",
    ] {
        let path = tmp.path().join("figures").join(name);
        assert!(files.contains(&path), "{name} not reported");
        let svg = fs::read_to_string(&path).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("<text"), "{name}");
    }
}

#[test]
fn regeneration_is_byte_identical_and_independent_of_the_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let first = tmp.path().join("first");
    let second = tmp.path().join("elsewhere").join("second");
    handmade(&first);
    handmade(&second);
    let read_all = |dir: &Path| -> Vec<(String, Vec<u8>)> {
        report(dir)
            .unwrap()
            .iter()
            .map(|p| {
                let name = p.strip_prefix(dir).unwrap().display().to_string();
                (name, fs::read(p).unwrap())
            })
            .collect()
    };
    let a = read_all(&first);
    let b = read_all(&first);
    let c = read_all(&second);
    assert_eq!(a.len(), 9);
    assert_eq!(a, b);
    assert_eq!(a, c);
}

#[test]
fn compare_gives_medians_tests_and_a_verdict() {
    let tmp = tempfile::tempdir().unwrap();
    handmade(tmp.path());
    let text = compare(tmp.path(), "alpha", "beta").unwrap();
    assert!(text.contains("t = (-1, -1, -1)") && text.contains("t = (1, -1, -1)"));
    // Holm across the two configurations: Wilcoxon 0.125 and 1 -> 0.25 and 1.
    assert!(
        text.contains("Wilcoxon p 0.125 (Holm 0.250, 4 pairs)"),
        "{text}"
    );
    assert!(text.contains("A12 0.938 (large)"), "{text}");
    assert!(text.contains("no significant difference"), "{text}");
    assert!(compare(tmp.path(), "alpha", "delta").is_err());

    // Seven replicates where alpha is always better by distinct margins: exact p = 2/128.
    let clear = tmp.path().join("clear");
    let manifest = MANIFEST
        .replace("replicates = 4", "replicates = 7")
        .replace("[[-1, -1, -1], [1, -1, -1]]", "[[-1, -1, -1]]");
    let mut runs = Vec::new();
    for k in 0..7 {
        let e = 0.2 + 0.1 * k as f64;
        runs.push(run("alpha", [-1, -1, -1], k, e, Status::Ok));
        runs.push(run("beta", [-1, -1, -1], k, 3.0 * e + 1.0, Status::Ok));
    }
    write_folder(&clear, &manifest, runs);
    let text = compare(&clear, "alpha", "beta").unwrap();
    assert!(text.contains("Wilcoxon p 0.0156"), "{text}");
    assert!(text.contains("alpha better than beta"), "{text}");
    let reverse = compare(&clear, "beta", "alpha").unwrap();
    assert!(reverse.contains("alpha better than beta"), "{reverse}");
}

#[test]
fn degenerate_folders_still_report() {
    let tmp = tempfile::tempdir().unwrap();
    // One solver, one replicate, unassembled.
    let lonely = tmp.path().join("lonely");
    let manifest = MANIFEST
        .replace("replicates = 4", "replicates = 1")
        .replace("[[-1, -1, -1], [1, -1, -1]]", "[[1, 1, 1]]");
    let mut r = run("alpha", [1, 1, 1], 0, 70.0, Status::Unassembled);
    r.a = 14.0;
    r.b = 35.0;
    r.c = 12.5;
    r.d = 12.5;
    r.e = 0.0;
    r.beta = 270.0;
    write_folder(&lonely, &manifest, vec![r]);
    let files = report(&lonely).unwrap();
    assert_eq!(files.len(), 7);
    let md = fs::read_to_string(lonely.join("summary.md")).unwrap();
    assert!(
        md.contains("| alpha | 0/1 | 0/1 | 0/1 | ∞ | ∞ | ∞ |"),
        "{md}"
    );
    assert!(md.contains("(none)"));
    // No runs at all.
    let empty = tmp.path().join("empty");
    write_folder(&empty, MANIFEST, Vec::new());
    let files = report(&empty).unwrap();
    assert_eq!(files.len(), 2);
    assert!(
        fs::read_to_string(empty.join("summary.md"))
            .unwrap()
            .contains("No runs")
    );
}
