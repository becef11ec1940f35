//! The report over a sweep (docs/manifest.md#sweep): for each point of the sweep, per configuration and solver,
//! the best and the median dense-sweep error of the `ok` runs with the achieved minimum
//! transmission angle, as `sweep.csv`, a Markdown table in `sweep.md` and one figure per swept
//! field; and, when the transmission floor is swept, the Pareto front of
//! (max error, min transmission angle) over every `ok` final design.
//!
//! A design's error is `max |eps|` (eq. 31) over the turning directions its objective includes
//! (`max_err_deg`: with `turns = "both"` the worse of both turns, as in every other table), and its
//! transmission angle the least of the four joints' (docs/model.md#transmission-joints) over the same directions. A design
//! `p` dominates `q` when `err_p <= err_q` and `mu_p >= mu_q`, one of them strictly; the front is
//! the set of designs no other design dominates.

use std::fmt::Write as _;
use std::path::PathBuf;

use super::format::{configuration_label, sig};
use super::stats;
use super::tables::image;
use super::{Results, design_cells, design_columns, figures};
use crate::experiment::manifest::{MECHANISM_FIELD, swept_text};
use crate::experiment::records::{RunRecord, sign_columns};
use crate::model::{Configuration, Turns, VARIABLE_NAMES};

/// A sweep point's values as written (numbers, or a mechanism's name).
fn point_texts(point: &[f64], names: &[String]) -> Vec<String> {
    point
        .iter()
        .zip(names)
        .map(|(&v, name)| swept_text(name, v))
        .collect()
}

/// An `ok` final design with its sweep values, error and transmission angle.
#[derive(Debug, Clone, PartialEq)]
pub struct SweptRun {
    /// The run's row.
    pub run: RunRecord,
    /// Its sweep values, in the order of [`Sweep::names`](crate::experiment::manifest::Sweep::names).
    pub point: Vec<f64>,
    /// Max structural error over the directions optimized (degrees).
    pub error_deg: f64,
    /// Least transmission angle over the directions optimized (degrees).
    pub transmission_deg: f64,
}

/// Which of `points` (`(error, transmission)`: error minimized, transmission maximized) no other
/// point dominates.
pub fn non_dominated(points: &[(f64, f64)]) -> Vec<bool> {
    points
        .iter()
        .map(|&(e, m)| {
            !points
                .iter()
                .any(|&(e2, m2)| e2 <= e && m2 >= m && (e2 < e || m2 > m))
        })
        .collect()
}

/// The runs of a swept folder (or folders) with their sweep values (nothing when not swept).
fn swept_runs(results: &Results) -> Result<Vec<SweptRun>, String> {
    if results.manifest.sweep.fields.is_empty() {
        return Ok(Vec::new());
    }
    let both = results.manifest.objective.turns == Turns::Both;
    Ok(results
        .runs
        .iter()
        .map(|run| {
            let point = results.point_of(run).to_vec();
            let run = run.clone();
            let error_deg = run.max_err_deg;
            let transmission_deg = if both {
                run.min_transmission_deg.min(run.min_transmission_right_deg)
            } else {
                run.min_transmission_deg
            };
            SweptRun {
                run,
                point,
                error_deg,
                transmission_deg,
            }
        })
        .collect())
}

/// One row of `sweep.csv`: a sweep point, a configuration and a solver.
struct Row {
    point: Vec<f64>,
    configuration: Configuration,
    solver: String,
    /// What the solver minimized (`objective_kind` of its runs).
    kind: String,
    runs: usize,
    ok: Vec<SweptRun>,
}

fn rows(results: &Results, runs: &[SweptRun]) -> Vec<Row> {
    let mut out: Vec<Row> = Vec::new();
    for point in results.manifest.sweep.points() {
        for configuration in results.configurations() {
            for solver in results.solvers() {
                let here: Vec<&SweptRun> = runs
                    .iter()
                    .filter(|r| {
                        r.point == point
                            && r.run.configuration() == Some(configuration)
                            && r.run.solver == solver
                    })
                    .collect();
                if here.is_empty() {
                    continue;
                }
                out.push(Row {
                    point: point.clone(),
                    configuration,
                    solver: solver.clone(),
                    kind: here[0].run.objective_kind.clone(),
                    runs: here.len(),
                    ok: here
                        .into_iter()
                        .filter(|r| crate::report::is_ok(&r.run))
                        .cloned()
                        .collect(),
                });
            }
        }
    }
    out
}

impl Row {
    /// The best `ok` run (least error).
    fn best(&self) -> Option<&SweptRun> {
        self.ok
            .iter()
            .min_by(|a, b| a.error_deg.total_cmp(&b.error_deg))
    }

    fn median_error(&self) -> Option<f64> {
        let errors: Vec<f64> = self.ok.iter().map(|r| r.error_deg).collect();
        (!errors.is_empty()).then(|| stats::median(&errors))
    }
}

/// Writes `sweep.csv`, `sweep.md` and the sweep figures of a swept folder; nothing for an unswept
/// one. Returns the files written.
pub fn write(results: &Results) -> Result<Vec<PathBuf>, String> {
    let runs = swept_runs(results)?;
    if runs.is_empty() {
        return Ok(Vec::new());
    }
    let names = results.manifest.sweep.names();
    let rows = rows(results, &runs);
    let mut written = Vec::new();
    let mut put = |name: String, text: String| -> Result<(), String> {
        let path = results.dir.join(name);
        std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
        written.push(path);
        Ok(())
    };

    let empty = |x: Option<f64>| x.map_or(String::new(), |v| v.to_string());
    let mut csv = names.join(",");
    csv.push_str(
        ",t1,t2,t3,solver,runs,ok,best_err_deg,median_err_deg,best_transmission_deg,\
         median_transmission_deg\n",
    );
    for row in &rows {
        let best = row.best();
        let transmissions: Vec<f64> = row.ok.iter().map(|r| r.transmission_deg).collect();
        let median_transmission =
            (!transmissions.is_empty()).then(|| stats::median(&transmissions));
        let (t1, t2, t3) = sign_columns(row.configuration);
        let sign = |t: Option<i8>| t.map_or_else(String::new, |t| t.to_string());
        let (t2, t3) = (sign(t2), sign(t3));
        let point = point_texts(&row.point, &names);
        writeln!(
            csv,
            "{},{t1},{t2},{t3},{},{},{},{},{},{},{}",
            point.join(","),
            row.solver,
            row.runs,
            row.ok.len(),
            empty(best.map(|b| b.error_deg)),
            empty(row.median_error()),
            empty(best.map(|b| b.transmission_deg)),
            empty(median_transmission),
        )
        .expect("writing to a String");
    }
    put("sweep.csv".into(), csv)?;

    let mut md = String::from("# Sweep\n\n");
    writeln!(
        md,
        "Swept: {}. Error: max |eps| over the turning directions optimized; transmission: the \
         least of the four joints' angles (docs/model.md#transmission-joints) of that run's design. `ok` runs only.\n",
        names
            .iter()
            .map(|n| format!("`{n}`"))
            .collect::<Vec<_>>()
            .join(", ")
    )
    .expect("writing to a String");
    let header: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    writeln!(
        md,
        "| {} | configuration | solver | ok/runs | best error (deg) | median error (deg) | \
         transmission of best (deg) |",
        header.join(" | ")
    )
    .expect("writing to a String");
    writeln!(md, "|{}", "---|".repeat(names.len() + 6)).expect("writing to a String");
    for row in &rows {
        let best = row.best();
        let point = point_texts(&row.point, &names);
        let configuration = configuration_label(row.configuration);
        writeln!(
            md,
            "| {} | {configuration} | {} | {}/{} | {} | {} | {} |",
            point.join(" | "),
            row.solver,
            row.ok.len(),
            row.runs,
            best.map_or("–".into(), |b| sig(b.error_deg, 4)),
            row.median_error().map_or("–".into(), |m| sig(m, 4)),
            best.map_or("–".into(), |b| sig(b.transmission_deg, 3)),
        )
        .expect("writing to a String");
    }

    let figures_dir = results.dir.join("figures");
    std::fs::create_dir_all(&figures_dir).map_err(|e| format!("{}: {e}", figures_dir.display()))?;
    md.push('\n');
    for (f, name) in names.iter().enumerate() {
        if name == MECHANISM_FIELD {
            // Mechanisms are no axis: they are compared in a table and a figure of their own.
            continue;
        }
        let svg = figures::sweep::field_figure(&field_series(&rows, &names, f), name)?;
        let file = format!("sweep-{}.svg", name.replace('.', "-"));
        md.push_str(&image(
            &format!("Best and median error against `{name}`"),
            &file,
        ));
        put(format!("figures/{file}"), svg)?;
    }
    md.truncate(md.trim_end().len());
    md.push('\n');

    md.push_str(&best_by_point(&rows, &names));
    if let Some(m) = names.iter().position(|n| n == MECHANISM_FIELD) {
        let (text, figures) = mechanism_comparison(results, &rows, &names, m)?;
        md.push_str(&text);
        for (name, svg) in figures {
            put(name, svg)?;
        }
    }

    if names.iter().any(|n| n == "objective.min_transmission_deg") {
        let ok: Vec<&SweptRun> = runs
            .iter()
            .filter(|r| crate::report::is_ok(&r.run))
            .collect();
        let points: Vec<(f64, f64)> = ok
            .iter()
            .map(|r| (r.error_deg, r.transmission_deg))
            .collect();
        let front = non_dominated(&points);
        let mut members: Vec<&SweptRun> = ok
            .iter()
            .zip(&front)
            .filter(|(_, on)| **on)
            .map(|(r, _)| *r)
            .collect();
        members.sort_by(|a, b| a.transmission_deg.total_cmp(&b.transmission_deg));
        writeln!(
            md,
            "\n## Pareto front: max error against min transmission angle\n\n{} of {} `ok` final \
             designs are non-dominated (no other design has no more error and no less \
             transmission angle, one strictly); runs that reach the same point at the same floor \
             with the same configuration and solver share a row (the design is the first \
             replicate's); the figure below the table draws them.\n",
            members.len(),
            ok.len()
        )
        .expect("writing to a String");
        let columns = design_columns(&results.manifest.mechanisms());
        writeln!(
            md,
            "| transmission (deg) | max error (deg) | floor (deg) | configuration | solver | \
             replicates | {} |\n|---|---|---|---|---|---|{}",
            columns
                .iter()
                .map(|&i| VARIABLE_NAMES[i])
                .collect::<Vec<_>>()
                .join(" | "),
            "---|".repeat(columns.len())
        )
        .expect("writing to a String");
        let floor_index = names
            .iter()
            .position(|n| n == "objective.min_transmission_deg")
            .expect("checked above");
        // Runs that reached the same point (to the printed digits) at the same floor with the
        // same configuration and solver are one row, their replicates listed.
        let mut listed: Vec<(Vec<String>, Vec<u64>, &SweptRun)> = Vec::new();
        for r in &members {
            let x = &r.run;
            let key = vec![
                sig(r.transmission_deg, 4),
                sig(r.error_deg, 4),
                r.point[floor_index].to_string(),
                format!(
                    "({})",
                    x.configuration().map_or_else(String::new, |c| c
                        .used_signs()
                        .iter()
                        .map(i8::to_string)
                        .collect::<Vec<_>>()
                        .join(", "))
                ),
                x.solver.clone(),
            ];
            match listed.iter_mut().find(|(k, _, _)| *k == key) {
                Some((_, replicates, _)) => replicates.push(x.replicate),
                None => listed.push((key, vec![x.replicate], r)),
            }
        }
        for (key, mut replicates, r) in listed {
            replicates.sort_unstable();
            let replicates: Vec<String> = replicates.iter().map(u64::to_string).collect();
            let x = &r.run;
            writeln!(
                md,
                "| {} | {} | {} |",
                key.join(" | "),
                replicates.join(", "),
                design_cells(x, &columns, 6).join(" | "),
            )
            .expect("writing to a String");
        }
        md.push('\n');
        md.push_str(&image(
            "Pareto front of max error against min transmission angle",
            "pareto.svg",
        ));
        put(
            "figures/pareto.svg".into(),
            figures::sweep::pareto_figure(&points, &front)?,
        )?;
    }
    put("sweep.md".into(), format!("{}\n", md.trim_end()))?;
    Ok(written)
}

/// The designer's chart: for every sweep point, the least error of any `ok` run over all
/// configurations and solvers, with the configuration and solver that reach it. Two swept fields
/// give a matrix (first field down, second across).
fn best_by_point(rows: &[Row], names: &[String]) -> String {
    let mut points: Vec<&Vec<f64>> = Vec::new();
    for row in rows {
        if !points.contains(&&row.point) {
            points.push(&row.point);
        }
    }
    let best_at = |point: &[f64]| -> Option<(&Row, &SweptRun)> {
        rows.iter()
            .filter(|r| r.point == point)
            .filter_map(|r| r.best().map(|b| (r, b)))
            .min_by(|a, b| a.1.error_deg.total_cmp(&b.1.error_deg))
    };
    let cell = |point: &[f64]| {
        best_at(point).map_or("– (no ok run)".to_string(), |(row, b)| {
            format!(
                "{} ({}) {}",
                sig(b.error_deg, 4),
                row.configuration,
                row.solver
            )
        })
    };
    let mut md = String::from(
        "\n## Best error for a vehicle\n\nThe least max error (deg) of any `ok` design at each \
         sweep point, over every configuration and solver, with the configuration and solver \
         that reach it.\n\n",
    );
    if names.len() == 2 {
        let mut across: Vec<f64> = Vec::new();
        let mut down: Vec<f64> = Vec::new();
        for p in &points {
            if !down.contains(&p[0]) {
                down.push(p[0]);
            }
            if !across.contains(&p[1]) {
                across.push(p[1]);
            }
        }
        let header: Vec<String> = across
            .iter()
            .map(|&v| format!("`{}` = {}", names[1], swept_text(&names[1], v)))
            .collect();
        writeln!(md, "| `{}` | {} |", names[0], header.join(" | ")).expect("writing to a String");
        writeln!(md, "|---|{}", "---|".repeat(across.len())).expect("writing to a String");
        for d in &down {
            let cells: Vec<String> = across.iter().map(|a| cell(&[*d, *a])).collect();
            writeln!(
                md,
                "| {} | {} |",
                swept_text(&names[0], *d),
                cells.join(" | ")
            )
            .expect("writing to a String");
        }
    } else {
        let header: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
        writeln!(
            md,
            "| {} | best error (deg), configuration, solver |",
            header.join(" | ")
        )
        .expect("writing to a String");
        writeln!(md, "|{}---|", "---|".repeat(names.len())).expect("writing to a String");
        for p in &points {
            let values = point_texts(p, names);
            writeln!(md, "| {} | {} |", values.join(" | "), cell(p)).expect("writing to a String");
        }
    }
    md
}

/// The best of some rows by a score of each: the score, the row and its best run.
fn least<'a>(
    rows: &[&'a Row],
    score: impl Fn(&Row) -> Option<f64>,
) -> Option<(f64, &'a Row, &'a SweptRun)> {
    rows.iter()
        .filter_map(|r| Some((score(r)?, *r, r.best()?)))
        .min_by(|a, b| a.0.total_cmp(&b.0))
}

/// The designer's comparison of a swept `mechanism` (docs/model.md): per mechanism and value of the other
/// swept field, over its configurations, the best and the best median error of the
/// least-squares and of the minimax solvers, with the configuration and solver that reach them,
/// the transmission angle of the best design, and how many configurations give an `ok` design;
/// and per value of the other field a figure of the best design's error curve of each mechanism.
fn mechanism_comparison(
    results: &Results,
    rows: &[Row],
    names: &[String],
    m: usize,
) -> Result<(String, Vec<(String, String)>), String> {
    let mut others: Vec<Vec<f64>> = Vec::new();
    for row in rows {
        let mut other = row.point.clone();
        other.remove(m);
        if !others.contains(&other) {
            others.push(other);
        }
    }
    let other_names: Vec<&String> = names
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != m)
        .map(|(_, n)| n)
        .collect();
    let mut md = String::from(
        "\n## Mechanisms compared\n\nPer mechanism, over all its configurations: the least max \
         error of any `ok` design and the least median error of the `ok` designs of one \
         configuration and solver, for the least-squares solvers (`objective_kind = \
         least_squares`) and the minimax ones; the least transmission angle of the best \
         design; and how many of the mechanism's configurations give an `ok` design at all. \
         Errors over the turning directions optimized (deg).\n\n",
    );
    let header: Vec<String> = other_names.iter().map(|n| format!("`{n}`")).collect();
    let lead = if header.is_empty() {
        String::new()
    } else {
        format!("{} | ", header.join(" | "))
    };
    writeln!(
        md,
        "| mechanism | {lead}configurations with an ok design | least squares: best | least squares: \
         best median | minimax: best | minimax: best median | transmission of the best (deg) |"
    )
    .expect("writing to a String");
    writeln!(md, "|{}", "---|".repeat(7 + other_names.len())).expect("writing to a String");
    let mut figures = Vec::new();
    let mut links = String::new();
    for other in &others {
        let mut series = Vec::new();
        for mechanism in results.manifest.mechanisms() {
            let code = crate::experiment::manifest::mechanism_code(mechanism);
            let here: Vec<&Row> = rows
                .iter()
                .filter(|r| {
                    let mut rest = r.point.clone();
                    let value = rest.remove(m);
                    value == code && &rest == other
                })
                .collect();
            if here.is_empty() {
                continue;
            }
            let configurations = Configuration::all_of(mechanism);
            let usable = configurations
                .iter()
                .filter(|c| {
                    here.iter()
                        .any(|r| r.configuration == **c && !r.ok.is_empty())
                })
                .count();
            let cell = |kind: &str, median: bool| {
                let of_kind: Vec<&Row> = here.iter().copied().filter(|r| r.kind == kind).collect();
                let found = if median {
                    least(&of_kind, Row::median_error)
                } else {
                    least(&of_kind, |r| r.best().map(|b| b.error_deg))
                };
                found.map_or("–".to_string(), |(value, row, _)| {
                    format!("{} ({}) {}", sig(value, 4), row.configuration, row.solver)
                })
            };
            let best = least(&here, |r| r.best().map(|b| b.error_deg));
            let values: Vec<String> = other
                .iter()
                .zip(&other_names)
                .map(|(&v, n)| swept_text(n, v))
                .collect();
            let lead = if values.is_empty() {
                String::new()
            } else {
                format!("{} | ", values.join(" | "))
            };
            writeln!(
                md,
                "| {mechanism} | {lead}{usable} of {} | {} | {} | {} | {} | {} |",
                configurations.len(),
                cell("least_squares", false),
                cell("least_squares", true),
                cell("minimax", false),
                cell("minimax", true),
                best.map_or("–".into(), |(_, _, b)| sig(b.transmission_deg, 3)),
            )
            .expect("writing to a String");
            if let Some((error, row, b)) = best {
                let curve = error_curve(results, &b.run)?;
                series.push((
                    format!(
                        "{mechanism} ({}) {}: {}°",
                        row.configuration,
                        row.solver,
                        sig(error, 3)
                    ),
                    curve,
                ));
            }
        }
        let suffix: String = other
            .iter()
            .zip(&other_names)
            .map(|(&v, n)| format!("-{}-{}", n.replace('.', "-"), swept_text(n, v)))
            .collect();
        let label: Vec<String> = other
            .iter()
            .zip(&other_names)
            .map(|(&v, n)| {
                format!(
                    "{} = {}",
                    n.rsplit('.').next().unwrap_or(n),
                    swept_text(n, v)
                )
            })
            .collect();
        let subtitle = if label.is_empty() {
            "the best ok design of each mechanism".to_string()
        } else {
            format!("the best ok design of each mechanism, {}", label.join(", "))
        };
        let name = format!("figures/mechanisms{suffix}.svg");
        let svg =
            figures::sweep::error_curves(&series, "Structural error of each mechanism", &subtitle)?;
        writeln!(links, "\n![{subtitle}]({name})").expect("writing to a String");
        figures.push((name, svg));
    }
    md.push_str(&links);
    Ok((md, figures))
}

/// The structural error (eq. 31) of a run's design along both turns of its objective's dense
/// sweep: `(inner angle, eps)`, right turns at negative inner angles.
fn error_curve(results: &Results, run: &RunRecord) -> Result<Vec<(f64, f64)>, String> {
    let objective = results
        .objective_of(run)
        .ok_or_else(|| format!("run {} has no configuration of its mechanism", run.run))?;
    let sweep =
        crate::model::metrics::sweep(&objective, &run.design(), objective.settings().sweep_points);
    let mut curve: Vec<(f64, f64)> = sweep
        .right_reachable()
        .iter()
        .rev()
        .map(|p| (-p.inner_deg, p.error_deg))
        .collect();
    if objective.settings().turns == Turns::Left {
        curve.clear();
    }
    curve.extend(sweep.left.iter().map(|p| (p.inner_deg, p.error_deg)));
    Ok(curve)
}

/// The series of the figure of swept field `f`: one per configuration and solver (and value of
/// the other field, if any), each `(swept value, best error, median error)` over the sweep
/// points with an `ok` run.
fn field_series(
    rows: &[Row],
    names: &[String],
    f: usize,
) -> Vec<(String, Vec<figures::sweep::SweepPoint>)> {
    let mut series: Vec<(String, Vec<figures::sweep::SweepPoint>)> = Vec::new();
    // One configuration needs no naming in every label.
    let one_configuration = rows
        .iter()
        .all(|r| r.configuration == rows[0].configuration);
    for row in rows {
        let others: Vec<String> = row
            .point
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != f)
            .map(|(i, &v)| {
                let field = names[i].rsplit('.').next().unwrap_or(&names[i]);
                format!("{field} = {}", swept_text(&names[i], v))
            })
            .collect();
        let configuration = if one_configuration {
            String::new()
        } else {
            format!("({}) ", row.configuration)
        };
        let label = format!("{configuration}{} {}", row.solver, others.join(" "))
            .trim_end()
            .to_string();
        let (Some(best), Some(median)) = (row.best(), row.median_error()) else {
            continue;
        };
        let entry = (row.point[f], best.error_deg, median);
        match series.iter_mut().find(|(l, _)| *l == label) {
            Some((_, points)) => points.push(entry),
            None => series.push((label, vec![entry])),
        }
    }
    series
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn the_front_is_exactly_the_non_dominated_points() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..50 {
            // Coarse values, so ties and duplicates occur.
            let points: Vec<(f64, f64)> = (0..40)
                .map(|_| {
                    (
                        f64::from(rng.random_range(0..8u8)),
                        f64::from(rng.random_range(0..8u8)),
                    )
                })
                .collect();
            let front = non_dominated(&points);
            assert!(front.iter().any(|&on| on));
            for (i, &(e, m)) in points.iter().enumerate() {
                let beaten = points
                    .iter()
                    .any(|&(e2, m2)| (e2 < e && m2 >= m) || (e2 <= e && m2 > m));
                assert_eq!(front[i], !beaten, "{:?}", points[i]);
            }
            // Along the front sorted by transmission, the error never decreases.
            let mut members: Vec<(f64, f64)> = points
                .iter()
                .zip(&front)
                .filter(|(_, on)| **on)
                .map(|(p, _)| *p)
                .collect();
            members.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.total_cmp(&b.0)));
            assert!(members.windows(2).all(|w| w[0].0 <= w[1].0), "{members:?}");
        }
        // A hand-made case: (1, 10) and (2, 20) are on it; (2, 10) and (3, 15) are not.
        let points = [(1.0, 10.0), (2.0, 20.0), (2.0, 10.0), (3.0, 15.0)];
        assert_eq!(non_dominated(&points), [true, true, false, false]);
    }
}
