//! How the designs of a scenario hold when built (docs/tolerance.md), from the `tol_` columns of
//! `runs.csv`: the tolerance box the folders state and the adjustment made before measuring, per
//! solver the statistics of its ok runs' worst-case error over the box, the worst-case
//! comparisons, and the most robust solver.

use super::pairwise::{Pairwise, correct, pairwise_on};
use super::{ok_values, worst_case_value};
use crate::experiment::manifest::ReportSettings;
use crate::experiment::records::RunRecord;
use crate::model::tolerance::{Adjust, Tolerance};
use crate::report::stats::{self, Resolution};
use crate::report::{Group, Results, bucket, is_ok, run_order};

/// The tolerance box of a report's `tol_` columns, as its folders' manifests state it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BuiltBox {
    /// Every folder with a `[tolerance]` table states this one.
    Stated(Tolerance),
    /// No folder's manifest has the table (the columns came from elsewhere).
    Unstated,
    /// The folders' tables differ.
    Differing,
}

impl BuiltBox {
    /// The box of `results`' tolerance columns; `None` when no run has `tol_worst_err_deg`.
    pub fn of(results: &Results) -> Option<BuiltBox> {
        if !results.runs.iter().any(|r| r.tol_worst_err_deg.is_some()) {
            return None;
        }
        let boxes: Vec<Tolerance> = results.sources.iter().filter_map(|s| s.tolerance).collect();
        Some(match boxes.split_first() {
            None => BuiltBox::Unstated,
            Some((first, rest)) if rest.iter().all(|t| t == first) => BuiltBox::Stated(*first),
            Some(_) => BuiltBox::Differing,
        })
    }

    /// The box as the headline, captions and figures name it: `±0.05 cm / ±0.1°`.
    pub fn label(&self) -> String {
        match self {
            BuiltBox::Stated(t) => format!("±{} cm / ±{}°", t.length, t.angle),
            BuiltBox::Unstated => "the box in manifest.toml".into(),
            BuiltBox::Differing => "the boxes in the folders' manifest.toml (they differ)".into(),
        }
    }

    /// What was done to a built linkage before it was measured, for the captions.
    pub fn adjustment(&self) -> &'static str {
        match self {
            BuiltBox::Stated(t) if t.adjust == Adjust::None => "as built, not adjusted",
            BuiltBox::Stated(_) => "after the toe adjustment",
            _ => "after the adjustment its manifest names",
        }
    }
}

/// How one solver's designs hold when built, in one scenario: the `tol_` columns of its ok runs.
#[derive(Debug, Clone)]
pub struct BuiltStats {
    /// Solver label.
    pub solver: String,
    /// Number of runs.
    pub runs: usize,
    /// Ok runs whose design was analysed over the box.
    pub analysed: usize,
    /// Its best design: the ok run first in [`run_order`], the run the report ranks best.
    pub best: Option<RunRecord>,
    /// Its median design: the lower median of its ok runs in [`run_order`] (of `n`, the one at
    /// `(n - 1) / 2` from 0), so that it is one real design, not an average of two.
    pub median: Option<RunRecord>,
    /// Median `tol_worst_err_deg` over the analysed ok runs (`NaN` without one).
    pub median_worst: f64,
}

impl BuiltStats {
    /// The statistics of a group.
    pub fn of(group: &Group, settings: &ReportSettings) -> BuiltStats {
        let mut ok: Vec<&RunRecord> = group.runs.iter().filter(|r| is_ok(r)).collect();
        ok.sort_by(|a, b| run_order(a, b, settings));
        let worst = ok_values(&group.runs, worst_case_value);
        BuiltStats {
            solver: group.solver.clone(),
            runs: group.runs.len(),
            analysed: worst.len(),
            best: ok.first().map(|r| (*r).clone()),
            median: ok.get(ok.len().saturating_sub(1) / 2).map(|r| (*r).clone()),
            median_worst: stats::median(&worst),
        }
    }
}

/// How the designs of one scenario hold when built.
#[derive(Debug, Clone)]
pub struct Built {
    /// One row per solver, in the scenario's order.
    pub groups: Vec<BuiltStats>,
    /// Every pair compared on the worst case ([`pairwise_on`] with [`worst_case_value`]),
    /// Holm-corrected within the scenario as a family of its own.
    pub pairs: Vec<Pairwise>,
    /// The most robust solver ([`most_robust`]), when one has an analysed ok run.
    pub robust: Option<usize>,
}

impl Built {
    /// The designs of one scenario, `best` the index of its headline's best solver.
    pub(super) fn of(
        groups: &[Group],
        best: Option<usize>,
        settings: &ReportSettings,
        resolution: Resolution,
    ) -> Built {
        let stats: Vec<BuiltStats> = groups.iter().map(|g| BuiltStats::of(g, settings)).collect();
        let mut pairs = Vec::new();
        for (i, a) in groups.iter().enumerate() {
            for b in &groups[i + 1..] {
                pairs.push(pairwise_on(a, b, resolution, worst_case_value));
            }
        }
        correct(&mut pairs);
        let robust = most_robust(&stats, best, resolution);
        Built {
            groups: stats,
            pairs,
            robust,
        }
    }
}

/// The most robust solver: the lowest median worst case over its analysed ok runs, medians in one
/// bucket of the error resolution tying; a tie goes to the headline's `best` (the most accurate
/// is then also the most robust), then to more analysed runs, then to the manifest's order.
pub fn most_robust(
    groups: &[BuiltStats],
    best: Option<usize>,
    resolution: Resolution,
) -> Option<usize> {
    let resolved = |i: usize| bucket(groups[i].median_worst, resolution.absolute);
    (0..groups.len())
        .filter(|&i| groups[i].analysed > 0)
        .min_by(|&i, &j| {
            resolved(i)
                .total_cmp(&resolved(j))
                .then((Some(j) == best).cmp(&(Some(i) == best)))
                .then(groups[j].analysed.cmp(&groups[i].analysed))
                .then(i.cmp(&j))
        })
}
