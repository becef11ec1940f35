//! SVG figures (plotters' SVG backend, which writes text as `<text>` and needs no font files):
//! convergence and COCO-style views per configuration (`coco`: runtime ECDF, ERT against
//! target, fixed-budget error) and over configurations, and the paper's Figs. 5–7 for one chosen
//! run.
//!
//! Every figure is built in memory and returned as a string, so the caller writes it and the
//! bytes depend only on the results folder and the [`Choice`]. The look (fonts, sub-pixel
//! coordinates, line looks, legends) is [`style`]'s; each other module draws one kind of figure.

mod angles;
mod coco;
mod convergence;
mod linkage;
pub mod style;
pub mod sweep;
mod tolerance;

use super::{Results, run_order, score};
use crate::experiment::records::RunRecord;
use crate::model::{Configuration, metrics};

/// Which run Figs. 5–7 show (`steerbench report --config --solver --replicate`). Each field left
/// out takes its default: the paper's configuration `(-1, -1, -1)`, the solver with the best
/// median score there (the best pipeline), and that solver's median run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Choice {
    /// The assembly configuration's signs (the mechanisms have one, two and three signs, so
    /// the signs say which mechanism's configuration they are).
    pub configuration: Option<Vec<i8>>,
    /// The solver label.
    pub solver: Option<String>,
    /// The replicate number.
    pub replicate: Option<u64>,
}

/// The run Figs. 5–7 show and why it was chosen (for the subtitle).
#[derive(Debug, Clone)]
pub struct Chosen<'r> {
    /// Its configuration.
    pub configuration: Configuration,
    /// The run.
    pub run: &'r RunRecord,
    /// Its sweep point (dotted field, value), empty without a sweep.
    pub sweep: Vec<(String, String)>,
    /// How it was chosen, e.g. "median of 30 runs".
    pub why: String,
}

impl Choice {
    /// The run this choice names in `results`, or an error naming the field that names nothing
    /// there (`Ok(None)` when the folder has no runs at all).
    pub fn resolve<'r>(&self, results: &'r Results) -> Result<Option<Chosen<'r>>, String> {
        if results.runs.is_empty() {
            return Ok(None);
        }
        let present = results.configurations();
        let labels = || {
            present
                .iter()
                .map(|c| super::format::configuration_label(*c))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let paper = Configuration::PAPER;
        let configuration = match &self.configuration {
            Some(signs) => match present.iter().find(|c| c.used_signs() == signs.as_slice()) {
                Some(&c) => c,
                None => {
                    let signs: Vec<String> = signs.iter().map(i8::to_string).collect();
                    return Err(format!(
                        "--config: no runs with configuration ({}) in {}; it has {}",
                        signs.join(", "),
                        results.dir.display(),
                        labels()
                    ));
                }
            },
            // Without runs of the paper's configuration, the configuration of the best run.
            None if present.contains(&paper) => paper,
            None => results.best_overall().map(|(c, _)| c).unwrap_or(present[0]),
        };
        let mut here: Vec<&RunRecord> = results
            .runs
            .iter()
            .filter(|r| r.configuration() == Some(configuration))
            .collect();
        // A swept folder solves one problem per sweep point: the figures show the point of the
        // configuration's best run (by `run_order`).
        let point: Vec<f64> = here
            .iter()
            .min_by(|a, b| run_order(a, b, &results.settings))
            .map_or_else(Vec::new, |best| results.point_of(best).to_vec());
        here.retain(|r| results.point_of(r) == point.as_slice());
        let sweep: Vec<(String, String)> = results
            .manifest
            .sweep
            .names()
            .into_iter()
            .zip(&point)
            .map(|(name, value)| (name, value.to_string()))
            .collect();
        let solvers: Vec<String> = results
            .solvers()
            .into_iter()
            .filter(|s| here.iter().any(|r| &r.solver == s))
            .collect();
        let runs_of = |solver: &str| -> Vec<&RunRecord> {
            let mut runs: Vec<&RunRecord> = here
                .iter()
                .copied()
                .filter(|r| r.solver == solver)
                .collect();
            runs.sort_by(|a, b| run_order(a, b, &results.settings));
            runs
        };
        let solver = match &self.solver {
            Some(s) if solvers.contains(s) => s.clone(),
            Some(s) => {
                return Err(format!(
                    "--solver: no runs of `{s}` with configuration {} in {}; it has {}",
                    super::format::configuration_label(configuration),
                    results.dir.display(),
                    solvers.join(", ")
                ));
            }
            // The best pipeline: the lowest median score, ties to the manifest's order.
            None => solvers
                .iter()
                .map(|s| (median_score(&runs_of(s)), s))
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map(|(_, s)| s.clone())
                .expect("a configuration with runs has a solver"),
        };
        let runs = runs_of(&solver);
        let (run, why) = match self.replicate {
            Some(k) => {
                let run = runs.iter().find(|r| r.replicate == k).ok_or_else(|| {
                    let mut have: Vec<u64> = runs.iter().map(|r| r.replicate).collect();
                    have.sort_unstable();
                    format!(
                        "--replicate: no replicate {k} of `{solver}` with configuration {} in {}; \
                         replicates are {}..={}",
                        super::format::configuration_label(configuration),
                        results.dir.display(),
                        have.first().copied().unwrap_or(0),
                        have.last().copied().unwrap_or(0)
                    )
                })?;
                (*run, format!("replicate {k} as asked"))
            }
            None => (
                runs[(runs.len() - 1) / 2],
                format!("median of {} runs", runs.len()),
            ),
        };
        Ok(Some(Chosen {
            configuration,
            run,
            sweep,
            why,
        }))
    }
}

/// The median [`score`] of sorted runs (the lower median for an even count).
fn median_score(sorted: &[&RunRecord]) -> f64 {
    sorted
        .get(sorted.len().saturating_sub(1) / 2)
        .map_or(f64::INFINITY, |r| score(r))
}

/// The figures drawn for every scenario, as file-name prefixes (`ert` is `ert-m1m1m1.svg`, see
/// [`scenario_file`]), in the order [`all`] draws them.
pub const SCENARIO_FIGURES: [&str; 4] = ["convergence", "ecdf", "ert", "fixed-budget"];

/// The prefix of a scenario's worst-case-against-nominal figure (`tolerance-m1m1m1.svg`), drawn
/// only when the report has tolerance columns.
pub const TOLERANCE_FIGURE: &str = "tolerance";

/// The runtime ECDF over every configuration.
pub const ECDF_ALL: &str = "ecdf-all.svg";

/// The paper's Figs. 7, 6 and 5 for the chosen run, in the order [`all`] draws them.
pub const CHOSEN_FIGURES: [&str; 3] = ["error.svg", "delta.svg", "linkage.svg"];

/// The file name of a scenario's figure: `{prefix}-{key slug}.svg`.
pub fn scenario_file(prefix: &str, key: &super::analysis::Key) -> String {
    format!("{prefix}-{}.svg", super::analysis::key_slug(key))
}

/// Every figure of the report as `(file name, SVG text)`, in a fixed order: per configuration
/// convergence, runtime ECDF, ERT against target and fixed-budget error (and, with tolerance
/// columns, the worst case against the nominal error); the ECDF over all
/// configurations; then `error.svg`, `delta.svg` and `linkage.svg` for the chosen run.
pub fn all(results: &Results, choice: &Choice) -> Result<Vec<(String, String)>, String> {
    let chosen = choice.resolve(results)?;
    let mut out = Vec::new();
    let solvers = results.solvers();
    let index = |name: &str| solvers.iter().position(|s| s == name).unwrap_or(0);
    let configurations = results.grouped();
    let built_box = super::analysis::BuiltBox::of(results);
    let budgets = super::analysis::fixed_budgets(results.manifest.budget);
    for c in &configurations {
        let key = c.key();
        // Titles name each swept field by its last part (`track`, not `vehicle.track`) to fit.
        let mut label = super::format::configuration_label(c.configuration);
        for (field, value) in &c.sweep {
            let short = field.rsplit('.').next().unwrap_or(field);
            label.push_str(&format!(", {short} = {value}"));
        }
        let [convergence_file, ecdf_file, ert_file, fixed_budget_file] =
            SCENARIO_FIGURES.map(|prefix| scenario_file(prefix, &key));
        out.push((
            convergence_file,
            convergence::figure(&label, &c.groups, &index)?,
        ));
        out.push((ecdf_file, coco::ecdf(&label, &c.groups, &index)?));
        out.push((ert_file, coco::ert(&label, &c.groups, &index)?));
        out.push((
            fixed_budget_file,
            coco::fixed_budget(&label, &c.groups, &budgets, &index)?,
        ));
        if let Some(bx) = &built_box {
            out.push((
                scenario_file(TOLERANCE_FIGURE, &key),
                tolerance::figure(&label, &c.groups, &index, bx)?,
            ));
        }
    }
    if !configurations.is_empty() {
        out.push((ECDF_ALL.into(), coco::ecdf_all(&configurations, &solvers)?));
    }
    if let Some(chosen) = chosen {
        let [error, delta, linkage] = chosen_figures(results, &chosen)?;
        out.extend(
            CHOSEN_FIGURES
                .iter()
                .map(|f| f.to_string())
                .zip([error, delta, linkage]),
        );
    }
    Ok(out)
}

/// Figs. 6, 5 and 7 of one chosen run, in the order of [`CHOSEN_FIGURES`]: its structural error,
/// its wheel angles against Ackermann's and its drawing, all of the linkage as its objective
/// builds it (aligned under `alignment = "toe"`).
pub fn chosen_figures(results: &Results, chosen: &Chosen<'_>) -> Result<[String; 3], String> {
    // Figs. 6 and 7 and the drawing read the same sweep of the same design: sweep it once.
    let objective = results
        .objective_of(chosen.run)
        .ok_or("a chosen run has a configuration")?;
    let sweep = metrics::sweep(
        &objective,
        &chosen.run.design(),
        objective.settings().sweep_points,
    );
    let max_inner = objective.vehicle().max_inner_deg;
    Ok([
        angles::error_figure(chosen, max_inner, &sweep)?,
        angles::delta_figure(chosen, max_inner, &sweep)?,
        linkage::figure(chosen, &objective, &sweep)?,
    ])
}

/// The subtitle naming the chosen run.
fn design_label(chosen: &Chosen<'_>) -> String {
    let key = super::analysis::Key {
        configuration: chosen.configuration,
        sweep: chosen.sweep.clone(),
    };
    format!(
        "{}, replicate {} ({}), t = {}",
        chosen.run.solver,
        chosen.run.replicate,
        chosen.why,
        super::analysis::key_label(&key)
    )
}

/// The least and largest of `values` (`(inf, -inf)` for none): what [`linear_range`] and
/// [`log_range`] pad.
fn extent(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    values
        .into_iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        })
}

/// A linear range that holds `lo..hi`, padded by 8 %, widened when degenerate.
fn linear_range(lo: f64, hi: f64) -> (f64, f64) {
    let (lo, hi) = if lo.is_finite() && hi.is_finite() && lo <= hi {
        (lo, hi)
    } else {
        (0.0, 1.0)
    };
    let span = hi - lo;
    if span < 1e-12 {
        let pad = lo.abs().max(1.0) * 0.1;
        return (lo - pad, hi + pad);
    }
    (lo - 0.08 * span, hi + 0.08 * span)
}

/// `n` log-spaced points from `lo` to `hi` inclusive (just `lo` when `hi <= lo`).
fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if hi <= lo || n < 2 {
        return vec![lo];
    }
    let (a, b) = (lo.ln(), hi.ln());
    (0..n)
        .map(|k| (a + (b - a) * k as f64 / (n - 1) as f64).exp())
        .collect()
}

/// A log range that holds `lo..hi` (positive), widened when empty or degenerate.
fn log_range(lo: f64, hi: f64, floor: f64) -> (f64, f64) {
    let lo = if lo.is_finite() && lo > 0.0 {
        lo.max(floor)
    } else {
        floor
    };
    let hi = if hi.is_finite() && hi > lo { hi } else { lo };
    if hi / lo < 1.5 {
        (lo / 2.0, hi * 2.0)
    } else {
        (lo, hi)
    }
}
