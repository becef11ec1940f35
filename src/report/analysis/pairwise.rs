//! The comparison of two solvers in one scenario (the rules of [`super`]): paired runs (same
//! replicate and seed) by the Wilcoxon signed-rank test on the score differences, with the
//! Hodges–Lehmann estimate of `score(a) - score(b)` as the direction; unpaired ones by the
//! Mann–Whitney U test, with `A12 = P(a < b) + P(a = b) / 2`; Holm's adjustment within each
//! scenario's family; the verdict at [`ALPHA`](crate::report::ALPHA), and whether any
//! arrangement of the scores could have reached it (the smallest attainable p).

use super::{Value, error_value, ok_count, ok_values};
use crate::report::format::sig;
use crate::report::stats::{self, MannWhitney, PMethod, Resolution, Wilcoxon};
use crate::report::{ALPHA, Group, score_with};

/// The verdict of a comparison (`comparisons.csv` spelling by [`Verdict::as_str`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// `a` has lower scores.
    ABetter,
    /// `b` has lower scores.
    BBetter,
    /// No significant difference at [`ALPHA`] after Holm.
    NoDifference,
    /// Either has no ok run: nothing was tested.
    NotComparable,
}

impl Verdict {
    /// The CSV spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::ABetter => "a_better",
            Verdict::BBetter => "b_better",
            Verdict::NoDifference => "no_difference",
            Verdict::NotComparable => "not_comparable",
        }
    }
}

/// The test behind a comparison.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Test {
    /// Paired runs: Wilcoxon signed-rank on the resolved differences.
    Wilcoxon(Wilcoxon),
    /// Unpaired runs: Mann–Whitney U on the resolved scores.
    MannWhitney(MannWhitney),
}

impl Test {
    /// Its two-sided p-value.
    pub fn p(&self) -> f64 {
        match self {
            Test::Wilcoxon(w) => w.p,
            Test::MannWhitney(m) => m.p,
        }
    }

    /// Its name.
    pub fn name(&self) -> &'static str {
        match self {
            Test::Wilcoxon(_) => "wilcoxon",
            Test::MannWhitney(_) => "mann_whitney",
        }
    }

    /// How its p-value was computed.
    pub fn method(&self) -> PMethod {
        match self {
            Test::Wilcoxon(w) => w.method,
            Test::MannWhitney(m) => m.method,
        }
    }

    /// The smallest two-sided p-value any arrangement of its scores gives.
    pub fn min_attainable_p(&self) -> f64 {
        match self {
            Test::Wilcoxon(w) => w.min_attainable_p,
            Test::MannWhitney(m) => m.min_attainable_p,
        }
    }
}

/// A comparison of two solvers in one scenario.
#[derive(Debug, Clone)]
pub struct Pairwise {
    /// First solver.
    pub a: String,
    /// Second solver.
    pub b: String,
    /// Ok runs with a value (every ok run, for the error) and all runs of `a`.
    pub ok_a: (usize, usize),
    /// Ok runs with a value and all runs of `b`.
    pub ok_b: (usize, usize),
    /// Median value (max error, or what [`pairwise_on`] compares) of the ok runs of `a` (`NaN`
    /// without one).
    pub median_a: f64,
    /// Median value of the ok runs of `b`.
    pub median_b: f64,
    /// True when the runs pair up by replicate and seed.
    pub paired: bool,
    /// Number of pairs (0 when unpaired).
    pub pairs: usize,
    /// The test, when comparable.
    pub test: Option<Test>,
    /// Holm-adjusted p of the test.
    pub p_holm: Option<f64>,
    /// Hodges–Lehmann estimate of `score(a) - score(b)` (paired only; degrees).
    pub hodges_lehmann: Option<f64>,
    /// `A12 = P(score(a) < score(b)) + 0.5 P(tie)`, on resolved scores (when comparable).
    pub a12: Option<f64>,
    /// The verdict.
    pub verdict: Verdict,
    /// True when both have an ok run, each with a value ([`pairwise_on`]): a pair that is not is
    /// `not_comparable` and untested.
    pub comparable: bool,
}

impl Pairwise {
    /// Why a `no_difference` says nothing, when it says nothing: its test's smallest attainable p
    /// exceeds [`ALPHA`], so no arrangement of these scores could have been significant (Tarone
    /// 1990). `None` for any other verdict or a test that could have rejected.
    pub fn undetectable(&self) -> Option<String> {
        let test = self.test?;
        let least = test.min_attainable_p();
        if self.verdict != Verdict::NoDifference || least <= ALPHA {
            return None;
        }
        let least = sig(least, 3);
        Some(match test {
            Test::Wilcoxon(w) if w.n == 0 => {
                format!("every pair ties: nothing to test, smallest attainable p = {least}")
            }
            Test::Wilcoxon(w) => format!(
                "too few untied pairs to detect a difference: {} of {}, smallest attainable p = \
                 {least}",
                w.n,
                w.n + w.zeros
            ),
            Test::MannWhitney(m) => format!(
                "too few runs to detect a difference given their ties: {} and {}, smallest \
                 attainable p = {least}",
                m.n1, m.n2
            ),
        })
    }

    /// The verdict's CSV spelling, followed by [`Pairwise::undetectable`]'s reason when there is
    /// one: `no_difference (too few untied pairs to detect a difference: 3 of 30, ...)`.
    pub fn verdict_label(&self) -> String {
        match self.undetectable() {
            Some(why) => format!("{} ({why})", self.verdict.as_str()),
            None => self.verdict.as_str().to_string(),
        }
    }
}

/// The runs of two groups paired by (replicate, seed), as indices `(in a, in b)`, when every run
/// of each has exactly one partner; `None` otherwise.
fn pairing(a: &Group, b: &Group) -> Option<Vec<(usize, usize)>> {
    if a.runs.len() != b.runs.len() {
        return None;
    }
    a.runs
        .iter()
        .enumerate()
        .map(|(i, run)| {
            let mut partners = b
                .runs
                .iter()
                .enumerate()
                .filter(|(_, o)| o.replicate == run.replicate && o.seed == run.seed);
            let (j, _) = partners.next()?;
            if partners.next().is_some() {
                return None;
            }
            Some((i, j))
        })
        .collect()
}

/// Compares two groups on their scores (no correction yet; the verdict is set by [`correct`]).
pub fn pairwise(a: &Group, b: &Group, resolution: Resolution) -> Pairwise {
    pairwise_on(a, b, resolution, error_value)
}

/// [`pairwise`] on another value of an ok run, scored by [`score_with`] (failed runs at the
/// penalty, as in [`pairwise`]); the medians are of the ok runs' values. Two groups are
/// comparable when each has an ok run and every ok run of both has a value.
pub fn pairwise_on(a: &Group, b: &Group, resolution: Resolution, value: Value) -> Pairwise {
    let (ok_a, ok_b) = (ok_count(a, value), ok_count(b, value));
    let scores = |g: &Group| -> Option<Vec<f64>> {
        g.runs.iter().map(|r| score_with(r, value(r))).collect()
    };
    let (scores_a, scores_b) = (scores(a), scores(b));
    let comparable = ok_a.0 > 0 && ok_b.0 > 0 && scores_a.is_some() && scores_b.is_some();
    let pairing = pairing(a, b);
    let mut out = Pairwise {
        a: a.solver.clone(),
        b: b.solver.clone(),
        ok_a,
        ok_b,
        median_a: stats::median(&ok_values(&a.runs, value)),
        median_b: stats::median(&ok_values(&b.runs, value)),
        paired: pairing.is_some(),
        pairs: pairing.as_ref().map_or(0, Vec::len),
        test: None,
        p_holm: None,
        hodges_lehmann: None,
        a12: None,
        verdict: Verdict::NotComparable,
        comparable,
    };
    let (true, Some(scores_a), Some(scores_b)) = (comparable, scores_a, scores_b) else {
        return out;
    };
    let pooled = stats::resolve(&[scores_a.clone(), scores_b.clone()].concat(), resolution);
    let (ra, rb) = pooled.split_at(scores_a.len());
    out.a12 = stats::a12_lower_better(ra, rb);
    match pairing {
        Some(pairs) => {
            let x: Vec<f64> = pairs.iter().map(|&(i, _)| scores_a[i]).collect();
            let y: Vec<f64> = pairs.iter().map(|&(_, j)| scores_b[j]).collect();
            let d = stats::resolved_differences(&x, &y, resolution);
            out.hodges_lehmann = Some(stats::hodges_lehmann(&d) + 0.0);
            out.test = stats::wilcoxon_of_differences(&d).map(Test::Wilcoxon);
        }
        None => out.test = stats::mann_whitney_u(ra, rb).map(Test::MannWhitney),
    }
    out
}

/// Holm-corrects the tests of a family of comparisons (the comparable ones) and sets each verdict:
/// significant at [`ALPHA`] in the direction of the test's own estimate (Hodges–Lehmann when
/// paired, `A12` when not); a zero estimate is no difference.
pub fn correct(family: &mut [Pairwise]) {
    let tested: Vec<(usize, f64)> = family
        .iter()
        .enumerate()
        .filter_map(|(i, c)| c.test.map(|t| (i, t.p())))
        .collect();
    let adjusted = stats::holm(&tested.iter().map(|(_, p)| *p).collect::<Vec<_>>());
    for ((i, _), p) in tested.iter().zip(adjusted) {
        let c = &mut family[*i];
        c.p_holm = Some(p);
        let direction = match c.test {
            Some(Test::Wilcoxon(_)) => -c.hodges_lehmann.unwrap_or(0.0),
            _ => c.a12.unwrap_or(0.5) - 0.5,
        };
        c.verdict = if p > ALPHA || direction == 0.0 {
            Verdict::NoDifference
        } else if direction > 0.0 {
            Verdict::ABetter
        } else {
            Verdict::BBetter
        };
    }
    for c in family.iter_mut().filter(|c| c.test.is_none()) {
        c.verdict = if c.comparable {
            Verdict::NoDifference
        } else {
            Verdict::NotComparable
        };
    }
}

/// The comparison of two solvers among `pairs` (in either order) and whether it is stored as
/// `(a, b)`.
pub fn find_pair<'p>(pairs: &'p [Pairwise], a: &str, b: &str) -> Option<(&'p Pairwise, bool)> {
    pairs.iter().find_map(|p| {
        if p.a == a && p.b == b {
            Some((p, true))
        } else if p.a == b && p.b == a {
            Some((p, false))
        } else {
            None
        }
    })
}
