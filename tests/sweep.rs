//! Sweeps in manifests (docs/manifest.md#sweep): the plan's product and paired seeds, swept results equal to
//! unswept reruns of each value through shards, resume and merge, and bad sweep fields located.

mod common;

use std::fs;
use std::path::Path;
use std::process::Output;

use steerbench::experiment::manifest;
use steerbench::experiment::plan::plan;

const BASE: &str = r#"
name = "swept"
seed = 5
replicates = 2
configurations = [[-1, -1, -1], [1, -1, -1]]
budget = 600

[objective]
turns = "both"
fixed = { e = 0.0 }

[[solver]]
kind = "ga"
population = 10

[[solver]]
kind = "nelder_mead"
"#;

/// Runs the binary, which must succeed.
#[track_caller]
fn steerbench(dir: &Path, args: &[&str]) -> Output {
    common::ok(common::steerbench(dir, args))
}

/// The rows of a CSV file as maps from column name to text.
fn rows(path: &Path) -> Vec<Vec<(String, String)>> {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let headers = reader.headers().unwrap().clone();
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            headers
                .iter()
                .zip(r.iter())
                .map(|(h, v)| (h.to_string(), v.to_string()))
                .collect()
        })
        .collect()
}

fn without(row: &[(String, String)], columns: &[&str]) -> Vec<(String, String)> {
    row.iter()
        .filter(|(h, _)| !columns.contains(&h.as_str()))
        .cloned()
        .collect()
}

fn value<'a>(row: &'a [(String, String)], column: &str) -> &'a str {
    &row.iter().find(|(h, _)| h == column).unwrap().1
}

#[test]
fn the_plan_is_the_product_with_seeds_paired_across_sweep_values() {
    let text = format!(
        "{BASE}\n[sweep]\n\"vehicle.track\" = [60, 76, 90]\n\"vehicle.max_inner_deg\" = [35, 45]\n"
    );
    let m = manifest::parse(Path::new("m.toml"), &text).unwrap();
    assert_eq!(m.sweep.names(), ["vehicle.max_inner_deg", "vehicle.track"]);
    let points = m.sweep.points();
    assert_eq!(points.len(), 6);
    assert_eq!(points[0], [35.0, 60.0]);
    assert_eq!(points[5], [45.0, 90.0]);
    let runs = plan(&m);
    // 6 points x 2 configurations x 2 replicates x 2 solvers.
    assert_eq!(runs.len(), 6 * 2 * 2 * 2);
    assert!(runs.iter().enumerate().all(|(i, r)| r.index == i));
    let unswept = manifest::parse(Path::new("m.toml"), BASE).unwrap();
    let base_plan = plan(&unswept);
    for (k, block) in runs.chunks(base_plan.len()).enumerate() {
        for (run, base) in block.iter().zip(&base_plan) {
            assert_eq!(run.sweep_point, k);
            // Paired: the same seed, solver, configuration and replicate at every sweep point.
            assert_eq!(
                (run.seed, run.solver, run.configuration, run.replicate),
                (base.seed, base.solver, base.configuration, base.replicate)
            );
        }
        // Each point's problem is the manifest's with the point's values.
        let (vehicle, _) = m.problem_at(&points[k]);
        assert_eq!([vehicle.max_inner_deg, vehicle.track], points[k][..]);
        assert_eq!(vehicle.wheelbase, 140.0);
    }
}

#[test]
fn a_swept_run_through_shards_resume_and_merge_equals_unswept_reruns_of_each_value() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let swept = format!("{BASE}\n[sweep]\n\"objective.min_transmission_deg\" = [0, 30]\n");
    fs::write(d.join("swept.toml"), &swept).unwrap();
    // Shard 1 interrupted after one run and resumed; shard 2 straight through; merged.
    steerbench(
        d,
        &[
            "run",
            "swept.toml",
            "--out",
            "s1",
            "--shard",
            "1/2",
            "--stop-after",
            "1",
        ],
    );
    steerbench(
        d,
        &[
            "run",
            "swept.toml",
            "--out",
            "s1",
            "--shard",
            "1/2",
            "--resume",
        ],
    );
    steerbench(d, &["run", "swept.toml", "--out", "s2", "--shard", "2/2"]);
    steerbench(d, &["merge", "--out", "merged", "s1", "s2"]);
    let merged_runs = rows(&d.join("merged/runs.csv"));
    let merged_trace = rows(&d.join("merged/trace.csv"));
    let column = "objective.min_transmission_deg";
    // The sweep column comes last, after every fixed column.
    assert_eq!(merged_runs[0].last().unwrap().0, column);
    assert_eq!(merged_trace[0].last().unwrap().0, column);
    assert_eq!(merged_runs.len(), 2 * 8);
    for floor in ["0", "30"] {
        let text = BASE.replace(
            "turns = \"both\"",
            &format!("turns = \"both\"\nmin_transmission_deg = {floor}"),
        );
        let name = format!("floor{floor}.toml");
        fs::write(d.join(&name), text).unwrap();
        let out = format!("floor{floor}");
        steerbench(d, &["run", &name, "--out", &out]);
        let single = rows(&d.join(&out).join("runs.csv"));
        let swept_rows: Vec<_> = merged_runs
            .iter()
            .filter(|r| value(r, column) == floor)
            .collect();
        assert_eq!(swept_rows.len(), single.len());
        for (a, b) in swept_rows.iter().zip(&single) {
            assert_eq!(
                without(a, &["wall_ms", "run", column]),
                without(b, &["wall_ms", "run"])
            );
        }
        let single_trace = rows(&d.join(&out).join("trace.csv"));
        let swept_trace: Vec<_> = merged_trace
            .iter()
            .filter(|r| value(r, column) == floor)
            .collect();
        assert_eq!(swept_trace.len(), single_trace.len());
        for (a, b) in swept_trace.iter().zip(&single_trace) {
            assert_eq!(without(a, &["run", column]), without(b, &["run"]));
        }
    }
    // The report over the sweep: one sweep.csv row per floor, configuration and solver, and a
    // Pareto front whose listed designs no ok run of runs.csv dominates.
    steerbench(d, &["report", "merged"]);
    let table = rows(&d.join("merged/sweep.csv"));
    assert_eq!(table.len(), 2 * 2 * 2);
    assert!(d.join("merged/figures/pareto.svg").exists());
    assert!(
        d.join("merged/figures/sweep-objective-min_transmission_deg.svg")
            .exists()
    );
    let ok: Vec<(f64, f64)> = merged_runs
        .iter()
        .filter(|r| value(r, "status") == "ok")
        .map(|r| {
            let num = |c: &str| value(r, c).parse::<f64>().unwrap();
            (
                num("max_err_deg").max(num("max_err_right_deg")),
                num("min_transmission_deg").min(num("min_transmission_right_deg")),
            )
        })
        .collect();
    let summary = fs::read_to_string(d.join("merged/sweep.md")).unwrap();
    let front = summary.split("## Pareto front").nth(1).unwrap();
    let listed: Vec<(f64, f64)> = front
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| transmission"))
        .map(|l| {
            let cells: Vec<&str> = l.split('|').map(str::trim).collect();
            (cells[2].parse().unwrap(), cells[1].parse().unwrap())
        })
        .collect();
    assert!(!listed.is_empty());
    for &(e, m) in &listed {
        // Printed to four significant digits: dominance beyond that resolution.
        let beaten = ok
            .iter()
            .any(|&(e2, m2)| e2 < e * (1.0 - 1e-3) && m2 > m * (1.0 + 1e-3));
        assert!(!beaten, "({e}, {m}) is dominated");
    }

    // The designer's chart: per floor, the least best error of sweep.csv over configurations and
    // solvers (printed to four significant digits).
    let chart = summary
        .split("## Best error for a vehicle")
        .nth(1)
        .unwrap()
        .split("## Pareto front")
        .next()
        .unwrap();
    for floor in ["0", "30"] {
        let least = table
            .iter()
            .filter(|r| value(r, column) == floor)
            .filter_map(|r| value(r, "best_err_deg").parse::<f64>().ok())
            .fold(f64::INFINITY, f64::min);
        let line = chart
            .lines()
            .find(|l| l.starts_with(&format!("| {floor} |")))
            .unwrap_or_else(|| panic!("no row for floor {floor} in {chart}"));
        let printed: f64 = line
            .split('|')
            .nth(2)
            .unwrap()
            .split_whitespace()
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!((printed - least).abs() <= 5e-4 * least, "{line} vs {least}");
    }

    // summary.md and sweep.md say one thing: at every sweep point and configuration the
    // headline's best solver has the median error sweep.md gives it, and the configuration's best
    // (the "≤ best" target) is sweep.md's least best error (both over both turns).
    let headline_text = fs::read_to_string(d.join("merged/summary.md")).unwrap();
    let headline = headline_text
        .split("## Headline")
        .nth(1)
        .unwrap()
        .split("\n## ")
        .next()
        .unwrap();
    let mut checked = 0;
    for line in headline.lines().filter(|l| l.starts_with("| (")) {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        let (configuration, floor) = cells[1]
            .split_once(", objective.min_transmission_deg = ")
            .unwrap();
        let here: Vec<_> = table
            .iter()
            .filter(|r| value(r, column) == floor)
            .filter(|r| {
                let sign = |c: &str| value(r, c).to_string();
                format!("({}, {}, {})", sign("t1"), sign("t2"), sign("t3")) == configuration
            })
            .collect();
        assert!(!here.is_empty(), "{line}");
        let best_cell = cells[2];
        if best_cell.starts_with('—') {
            assert!(here.iter().all(|r| value(r, "ok") == "0"), "{line}");
            continue;
        }
        let named = best_cell.split("best: ").last().unwrap();
        let mut words = named.split_whitespace();
        let solver = words.next().unwrap();
        let median: f64 = words
            .find_map(|w| w.parse::<f64>().ok())
            .unwrap_or_else(|| panic!("no median in {best_cell}"));
        let row = here
            .iter()
            .find(|r| value(r, "solver") == solver)
            .unwrap_or_else(|| panic!("{solver} not in sweep.csv at {configuration} {floor}"));
        let swept_median: f64 = value(row, "median_err_deg").parse().unwrap();
        assert!(
            (median - swept_median).abs() <= 5e-4 * swept_median,
            "{line}: {solver} median {median} vs sweep.csv {swept_median}"
        );
        let least = here
            .iter()
            .filter_map(|r| value(r, "best_err_deg").parse::<f64>().ok())
            .fold(f64::INFINITY, f64::min);
        let best: f64 = cells[3]
            .split("≤ best ")
            .nth(1)
            .unwrap()
            .trim_end_matches('°')
            .parse()
            .unwrap();
        assert!(
            (best - least).abs() <= 5e-3 * least,
            "{line}: best {best} vs {least}"
        );
        checked += 1;
    }
    assert!(checked >= 2, "{headline}");

    // The main report never pools sweep points: each point's rows of stats.csv and
    // comparisons.csv equal those of the unswept rerun at that value (with the sweep column
    // appended), so the tests and rankings are over one problem each.
    for file in ["stats.csv", "comparisons.csv"] {
        let swept = rows(&d.join("merged").join(file));
        assert_eq!(swept[0].last().unwrap().0, column, "{file}");
        for floor in ["0", "30"] {
            let out = format!("floor{floor}");
            steerbench(d, &["report", &out]);
            let single = rows(&d.join(&out).join(file));
            let here: Vec<Vec<(String, String)>> = swept
                .iter()
                .filter(|r| value(r, column) == floor)
                .map(|r| without(r, &[column]))
                .collect();
            assert_eq!(here, single, "{file} at floor {floor}");
        }
    }

    // Several swept folders: the combined report keeps each folder's sweep values (two copies of
    // one folder give each stats row twice the runs, under renamed solvers), `compare` of a
    // folder with itself pairs every sweep point, and a folder of another sweep is refused.
    steerbench(d, &["report", "merged", "merged", "--out", "twice"]);
    let twice = rows(&d.join("twice/stats.csv"));
    let merged_stats = rows(&d.join("merged/stats.csv"));
    assert_eq!(twice.len(), 2 * merged_stats.len());
    assert!(twice.iter().all(|r| value(r, "runs") == "2"), "{twice:?}");
    assert_eq!(rows(&d.join("twice/sweep.csv")).len(), 2 * table.len());
    let compared = steerbench(d, &["compare", "merged", "merged", "--solvers", "ga,ga"]);
    let text = String::from_utf8_lossy(&compared.stdout);
    assert_eq!(
        text.matches("objective.min_transmission_deg = ").count(),
        2 * 2,
        "{text}"
    );
    let refused = common::steerbench(d, &["report", "merged", "floor0", "--out", "mixed"]);
    assert_eq!(refused.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&refused.stderr).contains("`sweep`"),
        "{}",
        String::from_utf8_lossy(&refused.stderr)
    );

    // The floor changed the answer (the sweep did something).
    let floors: Vec<&str> = merged_runs.iter().map(|r| value(r, "objective")).collect();
    assert_ne!(floors[..8], floors[8..]);
}

#[test]
fn bad_sweep_fields_are_located() {
    let cases: [(&str, &str, &str); 6] = [
        (
            "\"vehicle.tread\" = [70, 80]",
            "sweep.vehicle.tread",
            "not a numeric field",
        ),
        (
            "\"vehicle.pivot\" = [1, 2]",
            "sweep.vehicle.pivot",
            "not a numeric field",
        ),
        (
            "\"objective.min_transmission_deg\" = [10, 95]",
            "sweep.objective.min_transmission_deg",
            "95 must lie in [0, 90)",
        ),
        (
            "\"vehicle.track\" = [70, -1]",
            "sweep.vehicle.track",
            "positive length",
        ),
        ("\"vehicle.track\" = []", "sweep.vehicle.track", "empty"),
        (
            "\"objective.precision_points\" = [21, 10.5]",
            "sweep.objective.precision_points",
            "whole number",
        ),
    ];
    // The [sweep] header is on line 20 of the manifest, so the field's line is 21.
    let header_line = BASE.lines().count() + 2;
    for (entry, field, message) in cases {
        let text = format!("{BASE}\n[sweep]\n{entry}\n");
        let error = manifest::parse(Path::new("m.toml"), &text)
            .unwrap_err()
            .to_string();
        assert!(
            error.starts_with(&format!("m.toml:{}:", header_line + 1)),
            "{error}"
        );
        assert!(error.contains(&format!("field `{field}`")), "{error}");
        assert!(error.contains(message), "{error}");
    }
    let three = format!(
        "{BASE}\n[sweep]\n\"vehicle.track\" = [70]\n\"vehicle.wheelbase\" = [140]\n\"vehicle.pivot_y\" = [-27]\n"
    );
    let error = manifest::parse(Path::new("m.toml"), &three)
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("field `sweep`") && error.contains("one or two"),
        "{error}"
    );
}
