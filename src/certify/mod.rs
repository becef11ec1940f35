//! Certified global optima by interval branch and bound (issue 30, docs/certify.md).
//!
//! # The maths
//!
//! For a problem `min_{x in X0} phi(x)` over the manifest's box `X0` of free variables (the
//! least-squares `F` of eq. 12, or the minimax `M` of eq. 31 over the continuum of steering
//! angles, [`minimax`]), the search keeps a list of boxes that cover `X0` (the leaves of a
//! bisection tree) and, for each, a number `lb(X)` with `phi(x) >= lb(X)` for every `x` in `X`
//! (or a proof that no `x` in `X` is feasible); and an *incumbent* `x^`, a point whose value is
//! enclosed rigorously, `phi(x^) <= U`. Then
//!
//! ```text
//! min_X lb(X) <= min_{X0} phi <= U,
//! ```
//!
//! and the search ends when the gap `U - min_X lb(X)` is small: relative `1e-6` for least
//! squares, `1e-4` degrees for minimax. Each step takes the leaf of least bound (best first),
//! bisects it at the midpoint of its widest variable scaled by `X0`'s range, bounds both halves,
//! and drops (keeps as final leaves) those whose bound is within the target of `U`. `U` is
//! lowered by the `f64` objective at the midpoints of the boxes (the enclosure of the value at
//! the point, [`crate::model::interval_chain`], is what counts) and by the crate's local solver
//! (`src/solve/sqp`) started in the boxes of least bound.
//!
//! For least squares, `lb(X)` is the larger lower end of two enclosures of `F` over `X`: the
//! natural interval extension and the mean-value form `F(m) + G(X) (X - m)`, `G` the interval
//! gradient (docs/certify.md), whose overestimation falls as the square of the width, so the
//! boxes near the minimizer stop shrinking early (no cluster effect of first-order bounds).
//!
//! The tree is written in pre-order as a string (a digit: the box is split in that union-vector
//! variable at [`Interval::mid`]; `.`: a leaf bounded; `x`: a leaf proved infeasible), which
//! [`certificate::check`] walks to rebuild every leaf bit for bit and re-prove it.

pub mod certificate;
pub mod minimax;

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::model::design::N_VARS;
use crate::model::interval::Interval;
use crate::model::interval_chain::{DesignBox, IntervalModel};
use crate::model::{Design, Objective};
use crate::solve::sqp::{Sqp, SqpSettings};
use crate::solve::{Evaluator, Problem};

/// The least-squares target: relative gap `(U - L) / U`.
pub const LEAST_SQUARES_GAP: f64 = 1e-6;

/// One problem to certify: the objective, its interval model, the solver's view of it and the
/// root box.
#[derive(Debug, Clone)]
pub struct Setup {
    /// The `f64` objective.
    pub objective: Objective,
    /// Its interval model.
    pub model: IntervalModel,
    /// The free variables and bounds, as the solvers see them.
    pub problem: Problem,
    /// The root box (free variables their bounds, fixed ones points, unused ones 0).
    pub root: DesignBox,
}

impl Setup {
    /// The setup of a problem; an error when the mechanism has no interval chain.
    pub fn new(problem: Problem) -> Result<Setup, String> {
        let objective = problem.objective().clone();
        let model = IntervalModel::new(&objective)?;
        let mut root = [Interval::point(0.0); N_VARS];
        let template = problem.design(&vec![0.0; problem.dimension()]);
        for i in 0..N_VARS {
            root[i] = Interval::point(template[i]);
        }
        for (k, &i) in problem.free().iter().enumerate() {
            root[i] = Interval::new(problem.lower()[k], problem.upper()[k]);
        }
        Ok(Setup {
            objective,
            model,
            problem,
            root,
        })
    }

    /// The midpoint of a box as a design.
    pub fn mid(x: &DesignBox) -> Design {
        x.map(Interval::mid)
    }

    /// The free variable of widest width relative to the root's range (its union index).
    pub fn split_variable(&self, x: &DesignBox) -> usize {
        let mut best = (f64::NEG_INFINITY, self.problem.free()[0]);
        for &i in self.problem.free() {
            let scaled = x[i].width() / self.root[i].width();
            if scaled > best.0 {
                best = (scaled, i);
            }
        }
        best.1
    }
}

/// The two halves of a box bisected in union variable `i` at its [`Interval::mid`].
pub fn bisect(x: &DesignBox, i: usize) -> (DesignBox, DesignBox) {
    let m = x[i].mid();
    let (mut left, mut right) = (*x, *x);
    left[i] = Interval::new(x[i].lo, m);
    right[i] = Interval::new(m, x[i].hi);
    (left, right)
}

/// A leaf's bound: a lower bound of the objective over it, or a proof that nothing in it is
/// feasible.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bound {
    /// `phi >= value` on the box.
    Lower(f64),
    /// No point of the box is feasible.
    Infeasible,
}

/// The incumbent: a design and an enclosure of its value.
#[derive(Debug, Clone, PartialEq)]
pub struct Incumbent {
    /// The design (union vector).
    pub design: Design,
    /// The enclosure of its value; `value.hi` is the certified upper bound `U`.
    pub value: Interval,
    /// Its value by the `f64` model (the run's objective or metric).
    pub f64_value: f64,
}

/// What the search needs of an objective: bounds over boxes, incumbents from points and local
/// runs, and its stopping rule.
pub trait Bounder {
    /// The bound over a box, and the variable (union index) to split it in if the bounder has
    /// a preference.
    fn bound(&mut self, x: &DesignBox) -> (Bound, Option<usize>);
    /// Tries a point of a box (its midpoint) and, when `local` is set, a local run from it;
    /// returns a better incumbent when it finds one.
    fn try_box(
        &mut self,
        x: &DesignBox,
        local: bool,
        best: Option<&Incumbent>,
    ) -> Option<Incumbent>;
    /// Whether a bound is close enough to the upper bound `U` to stop refining.
    fn close_enough(&self, lower: f64, upper: f64) -> bool;
}

/// A node of the bisection tree.
#[derive(Debug, Clone, Copy)]
enum Node {
    Split(u8, u32, u32),
    Leaf(Bound),
}

/// The search's result.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The incumbent (none when no feasible point was proved).
    pub incumbent: Option<Incumbent>,
    /// The global lower bound: the least bound of a leaf (`+inf` when every leaf is infeasible).
    pub lower_bound: f64,
    /// Boxes bounded.
    pub boxes: u64,
    /// Leaves.
    pub leaves: u64,
    /// Wall time (seconds).
    pub seconds: f64,
    /// True when the gap met the target before the time limit.
    pub finished: bool,
    /// The tree in pre-order (module docs).
    pub tree: String,
}

#[derive(Debug)]
struct Open {
    lower: f64,
    node: u32,
    x: DesignBox,
    split: Option<usize>,
}

impl PartialEq for Open {
    fn eq(&self, other: &Open) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Open {}
impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Open) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Open {
    /// Reversed: the heap's top is the least bound.
    fn cmp(&self, other: &Open) -> Ordering {
        other
            .lower
            .total_cmp(&self.lower)
            .then(other.node.cmp(&self.node))
    }
}

/// Best-first branch and bound (module docs) from an incumbent, for at most `seconds`.
pub fn search(
    setup: &Setup,
    bounder: &mut dyn Bounder,
    mut incumbent: Option<Incumbent>,
    seconds: f64,
) -> Outcome {
    let start = Instant::now();
    let mut nodes: Vec<Node> = Vec::new();
    let mut heap = BinaryHeap::new();
    let mut boxes = 1u64;
    let (root_bound, root_split) = bounder.bound(&setup.root);
    nodes.push(Node::Leaf(root_bound));
    if let Bound::Lower(lower) = root_bound {
        heap.push(Open {
            lower,
            node: 0,
            x: setup.root,
            split: root_split,
        });
    }
    let mut finished = true;
    let mut pops = 0u64;
    let debug = std::env::var_os("STEERBENCH_CERTIFY_DEBUG").is_some();
    while let Some(open) = heap.pop() {
        let upper = incumbent.as_ref().map_or(f64::INFINITY, |i| i.value.hi);
        if bounder.close_enough(open.lower, upper) {
            heap.push(open);
            break;
        }
        if start.elapsed().as_secs_f64() > seconds {
            heap.push(open);
            finished = false;
            break;
        }
        pops += 1;
        if debug && pops.is_multiple_of(20_000) {
            eprintln!(
                "pop {pops}: lower {:e} upper {upper:e} open {} box {:?}",
                open.lower,
                heap.len(),
                setup
                    .problem
                    .free()
                    .iter()
                    .map(|&i| (open.x[i].lo, open.x[i].hi))
                    .collect::<Vec<_>>()
            );
        }
        let i = open
            .split
            .filter(|&i| open.x[i].width() > 1e-9 * setup.root[i].width())
            .unwrap_or_else(|| setup.split_variable(&open.x));
        if open.x[i].width() <= 4.0 * f64::EPSILON * open.x[i].mid().abs().max(1.0) {
            // Cannot be split further: keep it open (the gap stays).
            heap.push(open);
            finished = false;
            break;
        }
        let (left, right) = bisect(&open.x, i);
        let ids = [nodes.len() as u32, nodes.len() as u32 + 1];
        nodes[open.node as usize] = Node::Split(i as u8, ids[0], ids[1]);
        // Local runs from the boxes of least bound, at a thinning rate (pops 1, 2, 4, 8, ...,
        // then every 256th).
        let local = pops.is_power_of_two() || pops.is_multiple_of(256);
        for (k, child) in [left, right].into_iter().enumerate() {
            boxes += 1;
            let (bound, split) = bounder.bound(&child);
            nodes.push(Node::Leaf(bound));
            let Bound::Lower(lower) = bound else {
                continue;
            };
            if let Some(better) = bounder.try_box(&child, local && k == 0, incumbent.as_ref()) {
                incumbent = Some(better);
            }
            let upper = incumbent.as_ref().map_or(f64::INFINITY, |i| i.value.hi);
            if !bounder.close_enough(lower, upper) {
                heap.push(Open {
                    lower,
                    node: ids[k],
                    x: child,
                    split,
                });
            }
        }
    }
    let lower_bound = nodes
        .iter()
        .filter_map(|n| match n {
            Node::Leaf(Bound::Lower(l)) => Some(*l),
            _ => None,
        })
        .fold(f64::INFINITY, f64::min);
    let leaves = nodes.iter().filter(|n| matches!(n, Node::Leaf(_))).count() as u64;
    Outcome {
        incumbent,
        lower_bound,
        boxes,
        leaves,
        seconds: start.elapsed().as_secs_f64(),
        finished,
        tree: preorder(&nodes),
    }
}

/// The tree in pre-order (module docs).
fn preorder(nodes: &[Node]) -> String {
    let mut out = String::with_capacity(nodes.len());
    let mut stack = vec![0u32];
    while let Some(id) = stack.pop() {
        match nodes[id as usize] {
            Node::Split(i, left, right) => {
                out.push(char::from(b'0' + i));
                stack.push(right);
                stack.push(left);
            }
            Node::Leaf(Bound::Lower(_)) => out.push('.'),
            Node::Leaf(Bound::Infeasible) => out.push('x'),
        }
    }
    out
}

/// The leaves of a pre-order tree string over a root box, in order, with their marks (`.` or
/// `x`); an error for a malformed string.
pub fn leaves_of(tree: &str, root: &DesignBox) -> Result<Vec<(DesignBox, char)>, String> {
    let mut leaves = Vec::new();
    let mut stack = vec![*root];
    for c in tree.chars() {
        let x = stack
            .pop()
            .ok_or("the tree string has more nodes than its splits make")?;
        match c {
            '.' | 'x' => leaves.push((x, c)),
            '0'..='7' => {
                let i = c as usize - '0' as usize;
                let (left, right) = bisect(&x, i);
                stack.push(right);
                stack.push(left);
            }
            _ => return Err(format!("unexpected {c:?} in the tree string")),
        }
    }
    if !stack.is_empty() {
        return Err("the tree string ends before every box is a leaf".into());
    }
    Ok(leaves)
}

/// The least-squares bounder (module docs).
pub struct LeastSquares<'a> {
    setup: &'a Setup,
    local_runs: usize,
}

impl<'a> LeastSquares<'a> {
    /// The bounder of a setup.
    pub fn new(setup: &'a Setup) -> LeastSquares<'a> {
        LeastSquares {
            setup,
            local_runs: 0,
        }
    }

    /// The lower bound of `F` over a box (the natural extension and the mean-value forms,
    /// [`IntervalModel::objective_enclosure`]) and the variable of largest estimated effect
    /// `|dF/dx_i| w_i` over it (the smear rule), if the gradient is enclosed.
    pub fn lower_and_split(setup: &Setup, x: &DesignBox) -> (f64, Option<usize>) {
        let (f, gradient) = setup.model.objective_enclosure(x);
        let mut best: Option<(f64, usize)> = None;
        for &i in setup.problem.free() {
            let g = gradient[i];
            let smear = g.lo.abs().max(g.hi.abs()) * x[i].width();
            if smear.is_finite() && best.is_none_or(|(s, _)| smear > s) {
                best = Some((smear, i));
            }
        }
        (
            f.lo.max(0.0),
            best.filter(|(s, _)| *s > 0.0).map(|(_, i)| i),
        )
    }

    /// The lower bound of `F` over a box ([`LeastSquares::lower_and_split`]).
    pub fn lower(setup: &Setup, x: &DesignBox) -> f64 {
        Self::lower_and_split(setup, x).0
    }

    /// The incumbent of a design: the enclosure of `F` at the point.
    pub fn incumbent_at(setup: &Setup, design: &Design) -> Incumbent {
        Incumbent {
            design: *design,
            value: setup.model.parts(&design.map(Interval::point)).objective,
            f64_value: setup.objective.value(design),
        }
    }

    /// The crate's local solver from a point of the free variables: its final design.
    pub fn local_run(setup: &Setup, start: &[f64], budget: u64) -> Design {
        let sqp = Sqp {
            settings: SqpSettings::default(),
        };
        let mut evaluator = Evaluator::new(&setup.problem, budget);
        let refinement = sqp.refine(&mut evaluator, start);
        let z = match evaluator.best() {
            Some((value, z)) if value < refinement.value => z.to_vec(),
            _ => refinement.z,
        };
        setup.problem.design(&z)
    }

    /// A multistart of the local solver (the box's centre and `starts - 1` seeded random points):
    /// the best incumbent.
    pub fn multistart(setup: &Setup, starts: usize, seed: u64) -> Option<Incumbent> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut best: Option<Incumbent> = None;
        for k in 0..starts {
            let z = if k == 0 {
                setup.problem.free_part(&Setup::mid(&setup.root))
            } else {
                setup.problem.random_point(&mut rng)
            };
            let design = Self::local_run(setup, &z, 20_000);
            let candidate = Self::incumbent_at(setup, &design);
            if best
                .as_ref()
                .is_none_or(|b| candidate.value.hi < b.value.hi)
            {
                best = Some(candidate);
            }
        }
        best
    }
}

impl Bounder for LeastSquares<'_> {
    fn bound(&mut self, x: &DesignBox) -> (Bound, Option<usize>) {
        let (lower, split) = Self::lower_and_split(self.setup, x);
        (Bound::Lower(lower), split)
    }

    fn try_box(
        &mut self,
        x: &DesignBox,
        local: bool,
        best: Option<&Incumbent>,
    ) -> Option<Incumbent> {
        let upper = best.map_or(f64::INFINITY, |b| b.value.hi);
        let mid = Setup::mid(x);
        let mut found = None;
        if self.setup.objective.value(&mid) < upper {
            let candidate = Self::incumbent_at(self.setup, &mid);
            if candidate.value.hi < upper {
                found = Some(candidate);
            }
        }
        if local && self.local_runs < 64 {
            self.local_runs += 1;
            let z = self.setup.problem.free_part(&mid);
            let design = Self::local_run(self.setup, &z, 5_000);
            let candidate = Self::incumbent_at(self.setup, &design);
            let current = found.as_ref().map_or(upper, |f: &Incumbent| f.value.hi);
            if candidate.value.hi < current {
                found = Some(candidate);
            }
        }
        found
    }

    fn close_enough(&self, lower: f64, upper: f64) -> bool {
        upper - lower <= LEAST_SQUARES_GAP * upper
    }
}
