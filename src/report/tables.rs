//! The tables of the report: per solver and configuration, the order statistics of the best
//! objective and of the max structural error, success rates and ERT at error targets, failure
//! counts; the best design of every configuration (the paper's Table 2 analogue); pairwise tests
//! between solvers. Rendered as GitHub markdown (`summary.md`) and a booktabs LaTeX fragment
//! (`summary.tex`) from the same cells, with numbers at fixed significant digits.

use super::stats::{self, MannWhitney, Wilcoxon};
use super::{
    ALPHA, FAILED_RUN_PENALTY_DEG, Group, Results, attempt, configuration_slug, design_of, score,
    succeeds,
};
use crate::experiment::records::RunRecord;
use crate::model::{Configuration, Metrics, Status};

/// `x` with `digits` significant digits: plain decimals for `1e-3 <= |x| < 1e6`, scientific
/// (`1.23e-5`) otherwise; `0`, `∞`, `-∞` and `NaN` spelled out. Deterministic (Rust's float
/// formatting is exact round-half-to-even on the decimal expansion).
pub fn sig(x: f64, digits: usize) -> String {
    let digits = digits.max(1);
    if x.is_nan() {
        return "NaN".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "∞".into() } else { "-∞".into() };
    }
    if x == 0.0 {
        return "0".into();
    }
    let scientific = format!("{:.*e}", digits - 1, x);
    let (mantissa, exponent) = scientific
        .split_once('e')
        .expect("`{:e}` always has an `e`");
    let exponent: i32 = exponent.parse().expect("an integer exponent");
    if !(-3..6).contains(&exponent) {
        return format!("{mantissa}e{exponent}");
    }
    let rounded: f64 = scientific.parse().expect("a float");
    let decimals = (digits as i32 - 1 - exponent).max(0) as usize;
    format!("{rounded:.decimals$}")
}

/// A rank statistic (a multiple of 1/2): an integer, or one decimal.
pub fn half(x: f64) -> String {
    let x = x + 0.0;
    if x.fract() == 0.0 {
        format!("{x:.0}")
    } else {
        format!("{x:.1}")
    }
}

/// A configuration as `(t1, t2, t3)`.
pub fn configuration_label(configuration: Configuration) -> String {
    let [a, b, c] = configuration.signs();
    format!("({a}, {b}, {c})")
}

/// The statistics of one solver on one configuration.
#[derive(Debug, Clone)]
pub struct GroupStats {
    /// Solver label.
    pub solver: String,
    /// Number of runs.
    pub runs: usize,
    /// Runs with status `ok`.
    pub ok: usize,
    /// Runs with status `flipped`.
    pub flipped: usize,
    /// Runs with status `unassembled`.
    pub unassembled: usize,
    /// Best objective `F` over the runs (all statuses).
    pub objective: stats::Summary,
    /// `max_err_deg` over the runs (all statuses, as recorded).
    pub error: stats::Summary,
    /// Bootstrap 95 % CI of the median `max_err_deg`.
    pub error_ci: (f64, f64),
    /// Successful runs at each target.
    pub successes: Vec<usize>,
    /// ERT at each target (evaluations).
    pub ert: Vec<f64>,
}

impl GroupStats {
    /// The statistics of a group at the given targets.
    pub fn of(group: &Group, targets: &[(String, f64)]) -> GroupStats {
        let count = |s: Status| group.runs.iter().filter(|r| r.status == s).count();
        let objectives: Vec<f64> = group.runs.iter().map(|r| r.objective).collect();
        let errors: Vec<f64> = group.runs.iter().map(|r| r.max_err_deg).collect();
        let successes = targets
            .iter()
            .map(|(_, t)| group.runs.iter().filter(|r| succeeds(r, *t)).count())
            .collect();
        let ert = targets
            .iter()
            .map(|(_, t)| {
                let attempts: Vec<stats::Attempt> = group
                    .runs
                    .iter()
                    .zip(&group.traces)
                    .map(|(r, trace)| attempt(r, trace, *t))
                    .collect();
                stats::ert(&attempts)
            })
            .collect();
        GroupStats {
            solver: group.solver.clone(),
            runs: group.runs.len(),
            ok: count(Status::Ok),
            flipped: count(Status::Flipped),
            unassembled: count(Status::Unassembled),
            objective: stats::Summary::of(&objectives),
            error: stats::Summary::of(&errors),
            error_ci: stats::bootstrap_median_ci(&errors),
            successes,
            ert,
        }
    }
}

/// A comparison of two solvers on one configuration.
#[derive(Debug, Clone)]
pub struct Pairwise {
    /// First solver.
    pub a: String,
    /// Second solver.
    pub b: String,
    /// Median `max_err_deg` of `a` (as recorded, all runs).
    pub median_a: f64,
    /// Median `max_err_deg` of `b`.
    pub median_b: f64,
    /// Runs of `a` with status `ok`, and all its runs.
    pub ok_a: (usize, usize),
    /// Runs of `b` with status `ok`, and all its runs.
    pub ok_b: (usize, usize),
    /// Wilcoxon signed-rank on `score(a) - score(b)`, runs paired by replicate and seed.
    pub wilcoxon: Option<Wilcoxon>,
    /// Holm-adjusted Wilcoxon p.
    pub wilcoxon_holm: Option<f64>,
    /// Mann–Whitney U of `score(a)` against `score(b)`.
    pub mann_whitney: Option<MannWhitney>,
    /// Holm-adjusted Mann–Whitney p.
    pub mann_whitney_holm: Option<f64>,
    /// `A12 = P(score(a) < score(b)) + 0.5 P(=)`: above 0.5, `a` is better.
    pub a12: Option<f64>,
}

/// The scores of a group's runs.
fn scores(group: &Group) -> Vec<f64> {
    group.runs.iter().map(score).collect()
}

/// The recorded `max_err_deg` of a group's runs.
fn errors(group: &Group) -> Vec<f64> {
    group.runs.iter().map(|r| r.max_err_deg).collect()
}

/// Runs with status `ok`, and all runs, of a group.
fn ok_count(group: &Group) -> (usize, usize) {
    let ok = group.runs.iter().filter(|r| r.status == Status::Ok).count();
    (ok, group.runs.len())
}

/// The scores of two groups paired by (replicate, seed): runs of one replicate share a seed
/// (a paired design); unmatched runs are left out.
fn paired(a: &Group, b: &Group) -> (Vec<f64>, Vec<f64>) {
    let mut x = Vec::new();
    let mut y = Vec::new();
    for run in &a.runs {
        if let Some(other) = b
            .runs
            .iter()
            .find(|o| o.replicate == run.replicate && o.seed == run.seed)
        {
            x.push(score(run));
            y.push(score(other));
        }
    }
    (x, y)
}

/// Compares two groups (no correction yet).
fn pairwise(a: &Group, b: &Group) -> Pairwise {
    let (x, y) = paired(a, b);
    let (sa, sb) = (scores(a), scores(b));
    Pairwise {
        a: a.solver.clone(),
        b: b.solver.clone(),
        median_a: stats::median(&errors(a)),
        median_b: stats::median(&errors(b)),
        ok_a: ok_count(a),
        ok_b: ok_count(b),
        wilcoxon: stats::wilcoxon_signed_rank(&x, &y),
        wilcoxon_holm: None,
        mann_whitney: stats::mann_whitney_u(&sa, &sb),
        mann_whitney_holm: None,
        a12: stats::a12_lower_better(&sa, &sb),
    }
}

/// Holm-corrects the Wilcoxon and the Mann–Whitney p-values of a family of comparisons, each test
/// separately, over the comparisons where it could be computed.
fn correct(family: &mut [Pairwise]) {
    let wilcoxon: Vec<(usize, f64)> = family
        .iter()
        .enumerate()
        .filter_map(|(i, c)| c.wilcoxon.map(|w| (i, w.p)))
        .collect();
    let adjusted = stats::holm(&wilcoxon.iter().map(|(_, p)| *p).collect::<Vec<_>>());
    for ((i, _), p) in wilcoxon.iter().zip(adjusted) {
        family[*i].wilcoxon_holm = Some(p);
    }
    let mann_whitney: Vec<(usize, f64)> = family
        .iter()
        .enumerate()
        .filter_map(|(i, c)| c.mann_whitney.map(|m| (i, m.p)))
        .collect();
    let adjusted = stats::holm(&mann_whitney.iter().map(|(_, p)| *p).collect::<Vec<_>>());
    for ((i, _), p) in mann_whitney.iter().zip(adjusted) {
        family[*i].mann_whitney_holm = Some(p);
    }
}

/// The tables of one configuration.
#[derive(Debug, Clone)]
pub struct ConfigurationSummary {
    /// The configuration.
    pub configuration: Configuration,
    /// One row per solver.
    pub groups: Vec<GroupStats>,
    /// Every pair of solvers, in manifest order, Holm-corrected within the configuration.
    pub pairs: Vec<Pairwise>,
}

/// The best design of a configuration, re-evaluated.
#[derive(Debug, Clone)]
pub struct BestDesign {
    /// The configuration.
    pub configuration: Configuration,
    /// The run that found it.
    pub run: RunRecord,
    /// Its metrics, recomputed from the design and the manifest.
    pub metrics: Metrics,
}

/// Everything `summary.md` and `summary.tex` show.
#[derive(Debug, Clone)]
pub struct Summary {
    /// Manifest name.
    pub name: String,
    /// Manifest description.
    pub description: String,
    /// Budget per run (evaluations).
    pub budget: u64,
    /// Replicates per (solver, configuration) in the manifest.
    pub replicates: u64,
    /// Master seed.
    pub seed: u64,
    /// Number of runs in `runs.csv`.
    pub runs: usize,
    /// Error targets (label, degrees).
    pub targets: Vec<(String, f64)>,
    /// Per configuration.
    pub configurations: Vec<ConfigurationSummary>,
    /// Best design per configuration.
    pub best: Vec<BestDesign>,
    /// Solvers whose runs minimize the dense-sweep max error instead of `F` (SPEC §7).
    pub minimax_solvers: Vec<String>,
}

impl Summary {
    /// Computes every table of a results folder.
    pub fn of(results: &Results) -> Summary {
        let targets = results.targets();
        let configurations = results
            .grouped()
            .into_iter()
            .map(|c| {
                let groups = c
                    .groups
                    .iter()
                    .map(|g| GroupStats::of(g, &targets))
                    .collect();
                let mut pairs = Vec::new();
                for (i, a) in c.groups.iter().enumerate() {
                    for b in &c.groups[i + 1..] {
                        pairs.push(pairwise(a, b));
                    }
                }
                correct(&mut pairs);
                ConfigurationSummary {
                    configuration: c.configuration,
                    groups,
                    pairs,
                }
            })
            .collect();
        let best = results
            .configurations()
            .into_iter()
            .filter_map(|configuration| {
                let run = results.best_run(configuration)?.clone();
                let metrics = results.metrics(&run)?;
                Some(BestDesign {
                    configuration,
                    run,
                    metrics,
                })
            })
            .collect();
        Summary {
            name: results.manifest.name.clone(),
            description: results.manifest.description.clone(),
            budget: results.manifest.budget,
            replicates: results.manifest.replicates,
            seed: results.manifest.seed,
            runs: results.runs.len(),
            targets,
            configurations,
            best,
            minimax_solvers: minimax_solvers(results),
        }
    }

    /// The tables, as (caption, header, rows) triples, in document order, with the section each
    /// begins (if any).
    fn tables(&self) -> Vec<Block> {
        let mut blocks = Vec::new();
        for c in &self.configurations {
            let label = configuration_label(c.configuration);
            blocks.push(Block::Section(format!("Configuration t = {label}")));
            blocks.push(Block::Table(Table {
                caption: format!(
                    "Configuration {label}: best objective F and max structural error (degrees) \
                     over all runs; median, IQR (type-7 quartiles), min, max; 95 % bootstrap \
                     percentile CI of the median error ({} resamples, ChaCha8 seed {}).",
                    stats::BOOTSTRAP_RESAMPLES,
                    stats::BOOTSTRAP_SEED
                ),
                label: format!("tab:stats-{}", configuration_slug(c.configuration)),
                header: [
                    "solver",
                    "runs",
                    "ok",
                    "flipped",
                    "unassembled",
                    "F median",
                    "F IQR",
                    "F min",
                    "F max",
                    "err median",
                    "err 95% CI",
                    "err IQR",
                    "err min",
                    "err max",
                ]
                .map(String::from)
                .to_vec(),
                rows: c
                    .groups
                    .iter()
                    .map(|g| {
                        vec![
                            g.solver.clone(),
                            g.runs.to_string(),
                            g.ok.to_string(),
                            g.flipped.to_string(),
                            g.unassembled.to_string(),
                            sig(g.objective.median, 4),
                            sig(g.objective.iqr(), 3),
                            sig(g.objective.min, 4),
                            sig(g.objective.max, 4),
                            sig(g.error.median, 4),
                            format!("[{}, {}]", sig(g.error_ci.0, 3), sig(g.error_ci.1, 3)),
                            sig(g.error.iqr(), 3),
                            sig(g.error.min, 4),
                            sig(g.error.max, 4),
                        ]
                    })
                    .collect(),
            }));
            let mut header = vec!["solver".to_string()];
            header.extend(self.targets.iter().map(|(l, _)| format!("success ≤ {l}")));
            header.extend(self.targets.iter().map(|(l, _)| format!("ERT ≤ {l}")));
            blocks.push(Block::Table(Table {
                caption: format!(
                    "Configuration {label}: successes (status ok and max error at most the \
                     target) out of the runs, and ERT (COCO aRT, evaluations: evaluations of all \
                     runs until success or end, over the successes; hitting times resolved to \
                     the log-thinned trace rows; ∞ without success)."
                ),
                label: format!("tab:success-{}", configuration_slug(c.configuration)),
                header,
                rows: c
                    .groups
                    .iter()
                    .map(|g| {
                        let mut row = vec![g.solver.clone()];
                        row.extend(g.successes.iter().map(|s| format!("{s}/{}", g.runs)));
                        row.extend(g.ert.iter().map(|e| sig(*e, 3)));
                        row
                    })
                    .collect(),
            }));
            blocks.push(Block::Table(Table {
                caption: format!(
                    "Configuration {label}: pairwise comparisons of the max structural error \
                     (flipped and unassembled runs scored {FAILED_RUN_PENALTY_DEG} degrees plus \
                     their error, so worse than every ok run). Wilcoxon signed-rank test (runs \
                     paired by replicate seed, zero differences dropped, two-sided; exact p for \
                     n ≤ {} without ties, else normal approximation with tie and continuity \
                     correction; V = W+ of A - B) and Mann–Whitney U test (two-sided, normal \
                     approximation with tie and continuity correction; U of A); both \
                     Holm-corrected within the configuration. A12 = P(A < B) + 0.5 P(A = B), \
                     above 0.5 favours A (lower error is better).",
                    stats::WILCOXON_EXACT_MAX_N
                ),
                label: format!("tab:pairs-{}", configuration_slug(c.configuration)),
                header: [
                    "A",
                    "B",
                    "median err A",
                    "median err B",
                    "ok A",
                    "ok B",
                    "pairs",
                    "V",
                    "z",
                    "Wilcoxon p",
                    "Wilcoxon p (Holm)",
                    "U",
                    "MW p",
                    "MW p (Holm)",
                    "A12",
                    "effect",
                ]
                .map(String::from)
                .to_vec(),
                rows: c.pairs.iter().map(pair_row).collect(),
            }));
        }
        blocks.push(Block::Section(
            "Best design per configuration (Table 2 analogue)".into(),
        ));
        blocks.push(Block::Table(Table {
            caption: "Best design of each configuration (lowest score: ok first, then max \
                      structural error, then F), its metrics recomputed from the design and the \
                      manifest. Lengths in cm, angles in degrees."
                .into(),
            label: "tab:best".into(),
            header: [
                "t",
                "solver",
                "replicate",
                "a",
                "b",
                "c",
                "d",
                "e",
                "beta",
                "F",
                "max err",
                "at delta_i",
                "rms err",
                "max err right",
                "right locks",
                "min transmission",
                "status",
            ]
            .map(String::from)
            .to_vec(),
            rows: self
                .best
                .iter()
                .map(|b| {
                    let x = design_of(&b.run);
                    let m = &b.metrics;
                    let mut row = vec![
                        configuration_label(b.configuration),
                        b.run.solver.clone(),
                        b.run.replicate.to_string(),
                    ];
                    row.extend(x.iter().map(|v| sig(*v, 5)));
                    row.extend([
                        sig(m.objective, 4),
                        sig(m.max_err_deg, 4),
                        sig(m.worst_inner_deg, 3),
                        sig(m.rms_err_deg, 4),
                        sig(m.max_err_right_deg, 4),
                        if m.right_locks { "yes" } else { "no" }.to_string(),
                        sig(m.min_transmission_deg, 3),
                        m.status.as_str().to_string(),
                    ]);
                    row
                })
                .collect(),
        }));
        blocks
    }

    /// The header lines shared by both renderings.
    fn preamble(&self) -> Vec<String> {
        let targets: Vec<String> = self.targets.iter().map(|(l, _)| l.clone()).collect();
        vec![
            format!(
                "Experiment `{}`: {} runs; budget {} evaluations per run; {} replicates per \
                 solver and configuration; master seed {}.",
                self.name, self.runs, self.budget, self.replicates, self.seed
            ),
            format!(
                "Error targets (max structural error): {}.",
                targets.join(", ")
            ),
            "Statistics over all runs of a solver and configuration; a success requires status \
             ok. Tests: Wilcoxon signed-rank (paired by replicate seed) and Mann–Whitney U, \
             two-sided, Holm correction within each configuration; effect size Vargha–Delaney \
             A12 (negligible < 0.56 ≤ small < 0.64 ≤ medium < 0.71 ≤ large, symmetric about 0.5)."
                .into(),
        ]
        .into_iter()
        .chain(minimax_note(&self.minimax_solvers))
        .collect()
    }

    /// `summary.md`: GitHub markdown.
    pub fn markdown(&self) -> String {
        let mut out = format!("# Results: {}\n\n", self.name);
        if !self.description.is_empty() {
            out.push_str(&format!("{}\n\n", self.description));
        }
        for line in self.preamble() {
            out.push_str(&format!("{line}\n\n"));
        }
        if self.runs == 0 {
            out.push_str("No runs in `runs.csv`.\n");
            return out;
        }
        for block in self.tables() {
            match block {
                Block::Section(title) => out.push_str(&format!("## {title}\n\n")),
                Block::Table(table) => out.push_str(&table.markdown()),
            }
        }
        out
    }

    /// `summary.tex`: a LaTeX fragment (booktabs tables) to `\input`.
    pub fn latex(&self) -> String {
        let mut out = format!(
            "% steerbench report of experiment {}; generated by `steerbench report`.\n\
             % Needs \\usepackage{{booktabs}}.\n\n",
            tex_escape(&self.name)
        );
        for line in self.preamble() {
            out.push_str(&format!("{}\n\n", tex_escape(&line)));
        }
        if self.runs == 0 {
            out.push_str("No runs.\n");
            return out;
        }
        for block in self.tables() {
            match block {
                Block::Section(title) => {
                    out.push_str(&format!("\\subsection*{{{}}}\n\n", tex_escape(&title)))
                }
                Block::Table(table) => out.push_str(&table.latex()),
            }
        }
        out
    }
}

/// The cells of one comparison.
fn pair_row(c: &Pairwise) -> Vec<String> {
    let dash = || "—".to_string();
    let p = |v: Option<f64>| v.map_or_else(dash, |v| sig(v, 3));
    vec![
        c.a.clone(),
        c.b.clone(),
        sig(c.median_a, 4),
        sig(c.median_b, 4),
        format!("{}/{}", c.ok_a.0, c.ok_a.1),
        format!("{}/{}", c.ok_b.0, c.ok_b.1),
        c.wilcoxon.map_or("0".into(), |w| w.n.to_string()),
        c.wilcoxon.map_or_else(dash, |w| half(w.w_plus)),
        c.wilcoxon.map_or_else(dash, |w| sig(w.z, 3)),
        p(c.wilcoxon.map(|w| w.p)),
        p(c.wilcoxon_holm),
        c.mann_whitney.map_or_else(dash, |m| half(m.u1)),
        p(c.mann_whitney.map(|m| m.p)),
        p(c.mann_whitney_holm),
        c.a12.map_or_else(dash, |a| sig(a, 3)),
        c.a12
            .map_or_else(dash, |a| stats::a12_magnitude(a).to_string()),
    ]
}

/// A piece of the document.
enum Block {
    Section(String),
    Table(Table),
}

/// A table as cells.
struct Table {
    caption: String,
    label: String,
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    fn markdown(&self) -> String {
        let mut out = format!("{}\n\n", self.caption);
        let line = |cells: &[String]| format!("| {} |\n", cells.join(" | "));
        out.push_str(&line(&self.header));
        let align: Vec<String> = self
            .header
            .iter()
            .enumerate()
            .map(|(i, _)| if i == 0 { ":--" } else { "--:" }.to_string())
            .collect();
        out.push_str(&line(&align));
        if self.rows.is_empty() {
            let mut empty = vec!["(none)".to_string()];
            empty.resize(self.header.len(), String::new());
            out.push_str(&line(&empty));
        }
        for row in &self.rows {
            out.push_str(&line(row));
        }
        out.push('\n');
        out
    }

    fn latex(&self) -> String {
        let columns: String = std::iter::once('l')
            .chain(std::iter::repeat_n(
                'r',
                self.header.len().saturating_sub(1),
            ))
            .collect();
        let line = |cells: &[String]| {
            let escaped: Vec<String> = cells.iter().map(|c| tex_escape(c)).collect();
            format!("{} \\\\\n", escaped.join(" & "))
        };
        let mut out = String::from("\\begin{table}[htbp]\n\\centering\n\\scriptsize\n");
        out.push_str(&format!("\\caption{{{}}}\n", tex_escape(&self.caption)));
        out.push_str(&format!("\\label{{{}}}\n", self.label));
        out.push_str(&format!("\\begin{{tabular}}{{{columns}}}\n\\toprule\n"));
        out.push_str(&line(&self.header));
        out.push_str("\\midrule\n");
        for row in &self.rows {
            out.push_str(&line(row));
        }
        out.push_str("\\bottomrule\n\\end{tabular}\n\\end{table}\n\n");
        out
    }
}

/// Text made safe for LaTeX: its special characters escaped and the report's few Unicode symbols
/// written as math.
pub fn tex_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for ch in text.chars() {
        match ch {
            '\\' => out.push_str("\\textbackslash{}"),
            '&' | '%' | '$' | '#' | '_' | '{' | '}' => {
                out.push('\\');
                out.push(ch);
            }
            '~' => out.push_str("\\textasciitilde{}"),
            '^' => out.push_str("\\textasciicircum{}"),
            '`' => {}
            '°' => out.push_str("$^\\circ$"),
            '∞' => out.push_str("$\\infty$"),
            '≤' => out.push_str("$\\le$"),
            '–' => out.push_str("--"),
            '—' => out.push_str("---"),
            '<' => out.push_str("$<$"),
            '>' => out.push_str("$>$"),
            _ => out.push(ch),
        }
    }
    out
}

/// The text of [`super::compare`].
pub fn compare(results: &Results, a: &str, b: &str) -> Result<String, String> {
    let solvers = results.solvers();
    for name in [a, b] {
        if !solvers.iter().any(|s| s == name) {
            return Err(format!(
                "{}: no runs of solver `{name}` (solvers: {})",
                results.dir.join("runs.csv").display(),
                solvers.join(", ")
            ));
        }
    }
    if a == b {
        return Err(format!(
            "compare needs two different solvers, got `{a}` twice"
        ));
    }
    let mut rows: Vec<(Configuration, Pairwise)> = Vec::new();
    for c in results.grouped() {
        let ga = c.groups.iter().find(|g| g.solver == a);
        let gb = c.groups.iter().find(|g| g.solver == b);
        if let (Some(ga), Some(gb)) = (ga, gb) {
            rows.push((c.configuration, pairwise(ga, gb)));
        }
    }
    let mut family: Vec<Pairwise> = rows.iter().map(|(_, p)| p.clone()).collect();
    correct(&mut family);
    let mut out = format!(
        "{a} vs {b} in {}: max structural error (degrees; flipped and unassembled runs scored \
         {FAILED_RUN_PENALTY_DEG} + error, lower is better)\n\
         Wilcoxon signed-rank (paired by replicate seed) and Mann–Whitney U, two-sided, each \
         Holm-corrected across the {} configuration(s); A12 = P({a} < {b}) + 0.5 P(=); \
         verdicts at alpha = {ALPHA} on the Holm-adjusted Wilcoxon p (Mann–Whitney when no run \
         pairs).\n\n",
        results.dir.display(),
        family.len()
    );
    if family.is_empty() {
        out.push_str("No configuration has runs of both solvers.\n");
        return Ok(out);
    }
    for ((configuration, _), c) in rows.iter().zip(&family) {
        let p = |v: Option<f64>| v.map_or("—".to_string(), |v| sig(v, 3));
        let a12 = c.a12.unwrap_or(0.5);
        out.push_str(&format!(
            "t = {}: median max error {a} {} deg ({}/{} ok), {b} {} deg ({}/{} ok); Wilcoxon p {} (Holm {}, {} pairs); \
             Mann–Whitney p {} (Holm {}); A12 {} ({})\n  -> {}\n",
            configuration_label(*configuration),
            sig(c.median_a, 4),
            c.ok_a.0,
            c.ok_a.1,
            sig(c.median_b, 4),
            c.ok_b.0,
            c.ok_b.1,
            p(c.wilcoxon.map(|w| w.p)),
            p(c.wilcoxon_holm),
            c.wilcoxon.map_or(0, |w| w.n),
            p(c.mann_whitney.map(|m| m.p)),
            p(c.mann_whitney_holm),
            sig(a12, 3),
            stats::a12_magnitude(a12),
            verdict(c, a, b),
        ));
    }
    Ok(out)
}

/// One line: who is better, or that the data cannot tell.
fn verdict(c: &Pairwise, a: &str, b: &str) -> String {
    let (p, test) = match (c.wilcoxon_holm, c.mann_whitney_holm) {
        (Some(p), _) => (p, "Wilcoxon"),
        (None, Some(p)) => (p, "Mann–Whitney"),
        (None, None) => return "no data to compare".into(),
    };
    let a12 = c.a12.unwrap_or(0.5);
    if p <= ALPHA && a12 != 0.5 {
        let (winner, loser) = if a12 > 0.5 { (a, b) } else { (b, a) };
        format!(
            "{winner} better than {loser} (Holm-adjusted {test} p = {}, {} effect)",
            sig(p, 3),
            stats::a12_magnitude(a12)
        )
    } else {
        format!(
            "no significant difference at alpha = {ALPHA} (Holm-adjusted {test} p = {})",
            sig(p, 3)
        )
    }
}

// ---- The objective-kind mark (issue 8): which solvers are judged by another objective. ----

/// The solvers (in order of first appearance) with a run whose `objective_kind` is `minimax`.
fn minimax_solvers(results: &Results) -> Vec<String> {
    let mut solvers: Vec<String> = Vec::new();
    for run in &results.runs {
        if run.objective_kind == "minimax" && !solvers.contains(&run.solver) {
            solvers.push(run.solver.clone());
        }
    }
    solvers
}

/// The preamble line that marks minimax solvers, so that no reader takes them for better
/// optimizers of `F`.
fn minimax_note(solvers: &[String]) -> Option<String> {
    (!solvers.is_empty()).then(|| {
        let names: Vec<String> = solvers.iter().map(|s| format!("`{s}`")).collect();
        format!(
            "Objective kind minimax (the dense-sweep max structural error among designs that meet \
             every constraint on the sweep, SPEC §7; not `F`): {}.",
            names.join(", ")
        )
    })
}
