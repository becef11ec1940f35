//! The paper's continuous genetic algorithm (§5, eqs. 18–27).
//!
//! One generation: sort the population by cost, keep the best `N_sel = round(eta N)` (eq. 18),
//! mate pairs of them by single-gene blend crossover (eqs. 19–25), put the children in place of
//! the rows chosen by [`Replacement`], mutate `N_mut` random genes to uniform values in the bounds
//! (eqs. 26–27) sparing the `elitism` best rows, and evaluate only the chromosomes that are new or
//! changed. Every evaluation goes through the [`Evaluator`], which is checked before each one, so
//! the budget is met exactly and an unevaluated chromosome never counts as a result.
//!
//! Choices the paper leaves open (its §5 and Fig. 4 fix only eqs. 18–27):
//! - initial population: `N` chromosomes uniform in the bounds (eq. 27 with `X_n` uniform on
//!   [0, 1) applied to every gene); given `starts`, clamped into the box, take the first rows;
//! - ranking: a stable sort by `F`, so ties keep their row order;
//! - pairing (eqs. 19–20, "randomly crossed"): [`Pairing`], the two parents of a mating always
//!   different rows when `N_sel >= 2`;
//! - eq. 21 draws `alpha` 1-based; here `alpha` is uniform on `0..N_var`; `tau` of eqs. 22–23 is
//!   uniform on [0, 1);
//! - which rows the children (eqs. 24–25) take: [`Replacement`]; each mating gives two children,
//!   and when an odd number of rows is to be filled the last `H2` is dropped;
//! - mutation (eqs. 26–27): [`MutationRule`] sets how many genes; each picks a row uniformly
//!   among all but the `elitism` best (it may pick a row twice) and a gene uniformly;
//! - evaluation: only children and mutated rows are evaluated, in row order; a child equal to
//!   its parent (gene `alpha` unchanged, `P_ma = P_da`) keeps the parent's cost. If a generation
//!   changes nothing (e.g. `eta = 1` and no mutation) the GA stops with
//!   [`StopReason::Converged`].

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;

use super::{CANDIDATES, Evaluator, Solver, SolverOutput, StopReason};

/// How many genes mutate per generation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MutationRule {
    /// `N_mut = round(mu N)` genes (eq. 26, the paper's text).
    #[default]
    Paper,
    /// `N_mut = ceil(mu (N - 1) N_var)` genes (Haupt & Haupt, the paper's reference GA).
    Haupt,
}

/// How the selected chromosomes are paired for crossover.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Pairing {
    /// Parents drawn uniformly from the selected chromosomes (the paper: "randomly crossed").
    #[default]
    Random,
    /// Parents drawn with probability decreasing linearly in rank (Haupt & Haupt's rank weighting).
    RankWeighted,
}

/// Which rows the children replace.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Replacement {
    /// The `N - N_sel` discarded rows (Haupt & Haupt).
    #[default]
    Discarded,
    /// Every row but the elite ones.
    Generational,
}

/// Settings of [`Ga`]; defaults are the paper's (§6).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GaSettings {
    /// `N`, the population size (at least 2).
    pub population: usize,
    /// `eta`, the selection rate: `N_sel = round(eta N)` (eq. 18), in (0, 1], with `N_sel >= 1`.
    pub selection: f64,
    /// `mu`, the mutation rate (eq. 26), in [0, 1].
    pub mutation: f64,
    /// How `mu` turns into a number of mutated genes.
    pub mutation_rule: MutationRule,
    /// How parents are paired.
    pub pairing: Pairing,
    /// Which rows children replace.
    pub replacement: Replacement,
    /// Best chromosomes never mutated (the paper: 1), at most `population`.
    pub elitism: usize,
}

impl Default for GaSettings {
    fn default() -> Self {
        GaSettings {
            population: 100,
            selection: 0.7,
            mutation: 0.6,
            mutation_rule: MutationRule::Paper,
            pairing: Pairing::Random,
            replacement: Replacement::Discarded,
            elitism: 1,
        }
    }
}

impl GaSettings {
    /// Checks every setting's range; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        if self.population < 2 {
            return Err(format!(
                "population: {} must be at least 2",
                self.population
            ));
        }
        if !(self.selection > 0.0 && self.selection <= 1.0) {
            return Err(format!("selection: {} must lie in (0, 1]", self.selection));
        }
        if self.selected() == 0 {
            return Err(format!(
                "selection: {} keeps round({} * {}) = 0 chromosomes (eq. 18); at least 1 is needed",
                self.selection, self.selection, self.population
            ));
        }
        if !(0.0..=1.0).contains(&self.mutation) {
            return Err(format!("mutation: {} must lie in [0, 1]", self.mutation));
        }
        if self.elitism > self.population {
            return Err(format!(
                "elitism: {} must not exceed the population {}",
                self.elitism, self.population
            ));
        }
        Ok(())
    }

    /// `N_sel = round(eta N)` (eq. 18), never more than `N`.
    pub fn selected(&self) -> usize {
        ((self.selection * self.population as f64).round() as usize).min(self.population)
    }

    /// Genes mutated per generation in a problem with `n_var` variables: `round(mu N)` (eq. 26)
    /// or Haupt & Haupt's `ceil(mu (N - 1) N_var)`.
    pub fn mutated_genes(&self, n_var: usize) -> usize {
        let n = self.population as f64;
        match self.mutation_rule {
            MutationRule::Paper => (self.mutation * n).round() as usize,
            MutationRule::Haupt => (self.mutation * (n - 1.0) * n_var as f64).ceil() as usize,
        }
    }
}

/// The paper's GA.
#[derive(Debug, Clone, PartialEq)]
pub struct Ga {
    /// Its settings.
    pub settings: GaSettings,
}

/// One row of the population.
#[derive(Debug, Clone)]
struct Chromosome {
    genes: Vec<f64>,
    /// `F` of `genes`; `+inf` when not evaluated (budget spent first), so it sorts last.
    cost: f64,
    /// True once `cost` was computed by the evaluator for the current `genes`.
    evaluated: bool,
}

impl Chromosome {
    fn new(genes: Vec<f64>) -> Chromosome {
        Chromosome {
            genes,
            cost: f64::INFINITY,
            evaluated: false,
        }
    }
}

/// Evaluates every row not evaluated yet, in row order, while the budget lasts; returns how many
/// evaluations it made.
fn evaluate_pending(population: &mut [Chromosome], evaluator: &mut Evaluator<'_>) -> u64 {
    let mut made = 0;
    for row in population.iter_mut().filter(|row| !row.evaluated) {
        if evaluator.exhausted() {
            break;
        }
        row.cost = evaluator.value(&row.genes);
        row.evaluated = true;
        made += 1;
    }
    made
}

impl Ga {
    /// Draws the index of a parent among the `n_sel` selected rows (sorted best first).
    ///
    /// `Random`: uniform (the paper's "randomly crossed", §5.2). `RankWeighted`: rank `r`
    /// (0-based) with probability `(n_sel - r) / (n_sel (n_sel + 1) / 2)`, Haupt & Haupt's rank
    /// weighting.
    fn draw_parent(&self, rng: &mut ChaCha8Rng, n_sel: usize) -> usize {
        match self.settings.pairing {
            Pairing::Random => rng.random_range(0..n_sel),
            Pairing::RankWeighted => {
                let total = n_sel * (n_sel + 1) / 2;
                let mut ticket = rng.random_range(0..total);
                for r in 0..n_sel {
                    let weight = n_sel - r;
                    if ticket < weight {
                        return r;
                    }
                    ticket -= weight;
                }
                n_sel - 1
            }
        }
    }

    /// The father and mother of one mating: two different selected rows when `n_sel >= 2`
    /// (a chromosome mated with itself only clones; the paper is silent, so the second parent is
    /// redrawn until it differs), the single selected row twice otherwise.
    fn draw_pair(&self, rng: &mut ChaCha8Rng, n_sel: usize) -> (usize, usize) {
        let ma = self.draw_parent(rng, n_sel);
        if n_sel < 2 {
            return (ma, ma);
        }
        loop {
            let da = self.draw_parent(rng, n_sel);
            if da != ma {
                return (ma, da);
            }
        }
    }
}

impl Solver for Ga {
    fn solve(
        &self,
        evaluator: &mut Evaluator<'_>,
        rng: &mut ChaCha8Rng,
        starts: &[Vec<f64>],
    ) -> SolverOutput {
        let s = &self.settings;
        let problem = evaluator.problem();
        let n = s.population;
        let n_var = problem.dimension();
        let (lower, upper) = (problem.lower(), problem.upper());

        // Initial population uniform in the bounds (eq. 27 with X_n uniform); the given starts,
        // clamped into the bounds, take the first rows.
        let mut population: Vec<Chromosome> = (0..n)
            .map(|i| match starts.get(i) {
                Some(start) => Chromosome::new(problem.clamp(start)),
                None => Chromosome::new(problem.random_point(rng)),
            })
            .collect();
        evaluate_pending(&mut population, evaluator);

        let n_sel = s.selected();
        let n_mut = s.mutated_genes(n_var);
        let elite = s.elitism.min(n);
        let mut stop = StopReason::Budget;
        while !evaluator.exhausted() {
            // Rank by cost (stable, so ties keep their order and the run is reproducible).
            population.sort_by(|a, b| a.cost.total_cmp(&b.cost));

            // Children replace rows `first..n`: the discarded rows `N_sel..N` (Haupt & Haupt), or
            // every row but the elite ones. The parents are the `N_sel` best of the sorted
            // population, copied before any row is overwritten.
            let first = match s.replacement {
                Replacement::Discarded => n_sel,
                Replacement::Generational => elite,
            };
            let parents: Vec<Vec<f64>> = population[..n_sel]
                .iter()
                .map(|row| row.genes.clone())
                .collect();
            let parent_costs: Vec<f64> = population[..n_sel].iter().map(|row| row.cost).collect();
            let mut row = first;
            while row < n {
                let (ma, da) = self.draw_pair(rng, n_sel);
                // Eq. 21: alpha = ceil(rand N_var), here 0-based.
                let alpha = rng.random_range(0..n_var);
                // Eqs. 22–23, tau uniform on [0, 1).
                let tau: f64 = rng.random();
                let (pm, pd) = (parents[ma][alpha], parents[da][alpha]);
                let pn1 = pm - tau * (pm - pd);
                let pn2 = pd + tau * (pm - pd);
                // Eqs. 24–25: H1 is the father with gene alpha replaced, H2 the mother. A child
                // equal to its parent keeps the parent's cost (not re-evaluated).
                for (parent, gene) in [(ma, pn1), (da, pn2)] {
                    if row >= n {
                        break; // an odd number of rows to fill: the last H2 is dropped
                    }
                    let mut child = Chromosome::new(parents[parent].clone());
                    if gene == child.genes[alpha] && parent_costs[parent].is_finite() {
                        child.cost = parent_costs[parent];
                        child.evaluated = true;
                    } else {
                        child.genes[alpha] = gene;
                    }
                    population[row] = child;
                    row += 1;
                }
            }

            // Eqs. 26–27: N_mut genes, each of a row drawn uniformly among all but the `elitism`
            // best (rows are still in rank order there), set to a uniform value in its bounds.
            // A row may be drawn more than once.
            if elite < n {
                for _ in 0..n_mut {
                    let i = rng.random_range(elite..n);
                    let j = rng.random_range(0..n_var);
                    let u: f64 = rng.random();
                    population[i].genes[j] = (upper[j] - lower[j]) * u + lower[j];
                    population[i].evaluated = false;
                    population[i].cost = f64::INFINITY;
                }
            }

            // Only new or changed chromosomes cost evaluations.
            if evaluate_pending(&mut population, evaluator) == 0 && !evaluator.exhausted() {
                // Nothing changes from one generation to the next (e.g. eta = 1 with no
                // mutation): the GA cannot progress.
                stop = StopReason::Converged;
                break;
            }
        }

        population.sort_by(|a, b| a.cost.total_cmp(&b.cost));
        let mut candidates: Vec<Vec<f64>> = Vec::new();
        if let Some((_, best)) = evaluator.best() {
            candidates.push(best.to_vec());
        }
        for row in population.iter().filter(|row| row.evaluated) {
            if candidates.len() >= CANDIDATES {
                break;
            }
            if !candidates.contains(&row.genes) {
                candidates.push(row.genes.clone());
            }
        }
        SolverOutput { stop, candidates }
    }
}
