//! One descent of CMA-ES, the evolution strategy that the restarts of [`super`] run.
//!
//! One descent (Hansen, "The CMA Evolution Strategy: A Tutorial", arXiv:1604.00772, 2016; the
//! constants as pycma 4.x sets them, `cma/options_parameters.py`, `sigma_adaptation.py`,
//! `recombination_weights.py`): with mean `m`, step size `sigma`, covariance `C = B D^2 B^T`,
//! each generation samples `x_k = m + sigma y_k`, `y_k = B D z_k`, `z_k ~ N(0, I)`,
//! `k = 1..lambda`, ranks them by `f` and updates
//! - `m' = sum_{i<=mu} w_i x_{i:lambda}`, `y_w = (m' - m) / sigma`;
//! - `p_s = (1 - c_s) p_s + sqrt(c_s (2 - c_s) mu_eff) C^{-1/2} y_w`;
//! - `h_s = [|p_s|^2 / (1 - (1 - c_s)^{2g}) / n - 1 < 1 + 4 / (n + 1)]` (pycma's form);
//! - `p_c = (1 - c_c) p_c + h_s sqrt(c_c (2 - c_c) mu_eff) y_w`;
//! - `C' = (1 - c_1a - c_mu sum_i w_i) C + c_1 p_c p_c^T + c_mu sum_i w°_i y_i y_i^T`, with
//!   `c_1a = c_1 (1 - (1 - h_s) c_c (2 - c_c))`, `y_i = (x_{i:lambda} - m) / sigma`,
//!   `w°_i = w_i` for `w_i >= 0` and `w_i n / |C^{-1/2} y_i|^2` for the negative (active)
//!   weights (tutorial eqs. 46–47);
//! - `sigma' = sigma exp(min(1, (c_s / d_s)(|p_s| / E|N(0, I)| - 1)))`,
//!   `E|N(0, I)| ~ sqrt(n) (1 - 1 / (4n) + 1 / (21 n^2))`.
//!
//! Constants: `lambda = 4 + floor(3 ln n)`, raw weights `ln((lambda + 1) / 2) - ln i`, the
//! `mu = floor(lambda / 2)` positive ones normalized to sum 1, `mu_eff = 1 / sum w_i^2`;
//! `c_c = (4 + mu_eff / n) / (n + 4 + 2 mu_eff / n)`, `c_s = (mu_eff + 2) / (n + mu_eff + 3)`,
//! `d_s = 1 + 2 max(0, sqrt((mu_eff - 1) / (n + 1)) - 1) + c_s`,
//! `c_1 = min(1, lambda / 6) 2 / ((n + 1.3)^2 + mu_eff)`,
//! `c_mu = min(1 - c_1, 2 (1/4 + mu_eff + 1 / mu_eff - 2) / ((n + 2)^2 + mu_eff))`; the negative
//! weights sum to `-(1 + c_1 / c_mu)` (so `c_1 + c_mu sum w = 0`), limited to
//! `(1 - c_1 - c_mu) / (c_mu n)` and to `1 + 2 mu_eff^- / (mu_eff + 2)` (pycma's
//! `finalize_negative_weights`). `B` and `D` are recomputed (nalgebra's symmetric
//! eigendecomposition) once `lambda / ((c_1 + c_mu) n 10)` evaluations have passed since the
//! last one (the tutorial's lazy update, its `purecmaes.m`: `counteval - eigeneval >
//! lambda/(c1+cmu)/N/10`; pycma's `GaussFullSampler.update_now` with `lazy_update_gap =
//! 1 / (c_1 + c_mu) / n / 10` generations, the same gap). The gap is below one generation for
//! small `n` (at `n = 6`, `lambda = 9`: `c_1 + c_mu = 0.079`, 0.21 generations; a larger
//! `lambda` raises `c_mu` and shortens it), so here, as in pycma, `C` is decomposed every
//! generation; a longer gap would save time only by changing the search, and is not offered.
//!
//! Cost: a generation allocates nothing (the population, the sorted steps and the ranking live
//! in the [`Descent`]; the vector operations run on slices, doing nalgebra's operations in its
//! order), and for `n <= 8` the eigendecomposition runs on fixed-size matrices; both give the
//! same results to the bit as the dynamically sized nalgebra calls they replace (unit tests
//! below).
//!
//! A descent ends on pycma's termination criteria (defaults): `maxiter = 100 + 150 (n + 3)^2 /
//! sqrt(lambda)`, `tolfun = 1e-11` (this and the recent best values' ranges), `tolfunhist =
//! 1e-12`, `tolx = 1e-11` (`sigma sqrt(C_jj)` and `sigma p_c,j`), `tolfacupx = 1e3`,
//! `tolupsigma = 1e20`, `tolconditioncov = 1e14`, `noeffectcoord`, `noeffectaxis`,
//! `tolstagnation = 100 + 100 n^1.5 / lambda` and `tolflatfitness = 1`.
//!

use nalgebra::{DMatrix, DVector, SMatrix, SymmetricEigen};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// Why a descent ended (pycma's names).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    /// `maxiter` generations.
    MaxIter,
    /// All `sigma sqrt(C_jj)` and `sigma p_c,j` below `tolx`.
    TolX,
    /// The current and recent best values within `tolfun`.
    TolFun,
    /// The recent best values within `tolfunhist`.
    TolFunHist,
    /// A step size grew `tolfacupx` times its start.
    TolFacUpX,
    /// `sigma / max D` grew `tolupsigma` times `sigma_0`.
    TolUpSigma,
    /// The condition of `C` exceeds `tolconditioncov`.
    TolConditionCov,
    /// A coordinate step of `0.2 sigma sqrt(C_jj)` leaves the mean unchanged.
    NoEffectCoord,
    /// A step of `0.1 sigma` along a principal axis leaves the mean unchanged.
    NoEffectAxis,
    /// The best and median values stopped improving.
    TolStagnation,
    /// A quarter of the population ties with the best for more than one generation.
    TolFlatFitness,
}

/// The state of one descent, driven by [`Descent::ask`] and [`Descent::tell`] (pycma's
/// ask-and-tell interface), on an unbounded genotype.
#[derive(Debug, Clone)]
pub struct Descent {
    n: usize,
    lambda: usize,
    mu: usize,
    /// All `lambda` weights, the last `lambda - mu` negative.
    weights: Vec<f64>,
    /// Their sum (for the decay of `C`).
    weight_sum: f64,
    mueff: f64,
    cc: f64,
    cs: f64,
    c1: f64,
    cmu: f64,
    damps: f64,
    chi_n: f64,
    mean: DVector<f64>,
    sigma: f64,
    sigma0: f64,
    c: DMatrix<f64>,
    b: DMatrix<f64>,
    d: DVector<f64>,
    /// `C^{-1/2} = B D^{-1} B^T`.
    inv_sqrt_c: DMatrix<f64>,
    pc: DVector<f64>,
    ps: DVector<f64>,
    /// The asked genotypes, one per column (`n x lambda`), told back by [`Descent::tell`].
    population: DMatrix<f64>,
    /// `D z` of the point being sampled.
    dz: Vec<f64>,
    /// Column `i`: `y_{i:lambda} = (x_{i:lambda} - m) / sigma`, best first.
    steps: DMatrix<f64>,
    /// The population's indices, best first.
    order: Vec<usize>,
    /// `y_w` and `C^{-1/2} y_i` of the current generation.
    y_w: Vec<f64>,
    whitened: DVector<f64>,
    /// `B^T` and `B D^{-1}`, for `C^{-1/2}`.
    b_transposed: DMatrix<f64>,
    b_over_d: DMatrix<f64>,
    generation: u64,
    evaluations: u64,
    eigen_evaluations: u64,
    maxiter: f64,
    /// Best values of recent generations, newest first (pycma's `fit.hist`).
    hist: Vec<f64>,
    /// Best and median values of every fifth generation, newest first.
    hist_best: Vec<f64>,
    hist_median: Vec<f64>,
    /// The descent's best value and the evaluations when found.
    best: (f64, u64),
    flat_generations: u32,
    /// The last generation's sorted values.
    last_values: Vec<f64>,
}

impl Descent {
    /// A descent from `mean` with step size `sigma` and population `lambda` (at least 2).
    pub fn new(mean: &[f64], sigma: f64, lambda: usize) -> Descent {
        let n = mean.len();
        let nf = n as f64;
        let lf = lambda as f64;
        // Raw weights ln((lambda + 1) / 2) - ln i; positive ones sum to 1, negative to -1.
        let raw: Vec<f64> = (1..=lambda)
            .map(|i| ((lf + 1.0) / 2.0).ln() - (i as f64).ln())
            .collect();
        let mu = raw.iter().filter(|&&w| w > 0.0).count();
        let positive: f64 = raw[..mu].iter().sum();
        let mut weights: Vec<f64> = raw.iter().map(|w| w / positive).collect();
        let mueff = 1.0 / weights[..mu].iter().map(|w| w * w).sum::<f64>();
        let negative: f64 = weights[mu..].iter().sum();
        if negative != 0.0 {
            for w in &mut weights[mu..] {
                *w /= -negative;
            }
        }
        let cc = (4.0 + mueff / nf) / (nf + 4.0 + 2.0 * mueff / nf);
        let cs = (mueff + 2.0) / (nf + mueff + 3.0);
        let damps = 1.0 + 2.0 * (((mueff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + cs;
        let c1 = (lf / 6.0).min(1.0) * 2.0 / ((nf + 1.3).powi(2) + mueff);
        let cmu =
            (1.0 - c1).min(2.0 * (0.25 + mueff + 1.0 / mueff - 2.0) / ((nf + 2.0).powi(2) + mueff));
        // pycma's finalize_negative_weights: sum w^- = -(1 + c1 / cmu), then two limits.
        if mu < lambda && cmu > 0.0 {
            let neg_sum = |w: &[f64]| -w[mu..].iter().sum::<f64>();
            let sq: f64 = weights[mu..].iter().map(|w| w * w).sum();
            let mueff_minus = neg_sum(&weights).powi(2) / sq;
            let scale_to = |weights: &mut Vec<f64>, target: f64, only_down: bool| {
                let current = neg_sum(weights);
                if current > 0.0 && (!only_down || current > target) {
                    let factor = target / current;
                    for w in &mut weights[mu..] {
                        *w *= factor;
                    }
                }
            };
            scale_to(&mut weights, 1.0 + c1 / cmu, false);
            scale_to(&mut weights, (1.0 - c1 - cmu) / cmu / nf, true);
            scale_to(&mut weights, 1.0 + 2.0 * mueff_minus / (mueff + 2.0), true);
        }
        let weight_sum = weights.iter().sum();
        Descent {
            n,
            lambda,
            mu,
            weights,
            weight_sum,
            mueff,
            cc,
            cs,
            c1,
            cmu,
            damps,
            chi_n: nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf)),
            mean: DVector::from_column_slice(mean),
            sigma,
            sigma0: sigma,
            c: DMatrix::identity(n, n),
            b: DMatrix::identity(n, n),
            d: DVector::from_element(n, 1.0),
            inv_sqrt_c: DMatrix::identity(n, n),
            pc: DVector::zeros(n),
            ps: DVector::zeros(n),
            population: DMatrix::zeros(n, lambda),
            dz: vec![0.0; n],
            steps: DMatrix::zeros(n, lambda),
            order: (0..lambda).collect(),
            y_w: vec![0.0; n],
            whitened: DVector::zeros(n),
            b_transposed: DMatrix::identity(n, n),
            b_over_d: DMatrix::identity(n, n),
            generation: 0,
            evaluations: 0,
            eigen_evaluations: 0,
            maxiter: (100.0 + 150.0 * (nf + 3.0).powi(2) / lf.sqrt()).floor(),
            hist: Vec::new(),
            hist_best: Vec::new(),
            hist_median: Vec::new(),
            best: (f64::INFINITY, 0),
            flat_generations: 0,
            last_values: Vec::with_capacity(lambda),
        }
    }

    /// Caps the generations of this descent (BIPOP's small regime).
    pub fn limit_generations(&mut self, maxiter: f64) {
        self.maxiter = self.maxiter.min(maxiter);
    }

    /// `lambda`.
    pub fn population(&self) -> usize {
        self.lambda
    }

    /// The weights (positive ones first), for checks against pycma.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// `(mu_eff, c_c, c_s, c_1, c_mu, d_s)`, for checks against pycma.
    pub fn constants(&self) -> (f64, f64, f64, f64, f64, f64) {
        (self.mueff, self.cc, self.cs, self.c1, self.cmu, self.damps)
    }

    /// `lambda` new points `m + sigma B D z`, `z ~ N(0, I)`, one per column of the returned
    /// `n x lambda` matrix, which the descent keeps for [`Descent::tell`]; written over the last
    /// generation's, so a generation allocates nothing.
    pub fn ask(&mut self, rng: &mut ChaCha8Rng) -> &DMatrix<f64> {
        let (b, d) = (self.b.as_slice(), self.d.as_slice());
        for x in self.population.as_mut_slice().chunks_exact_mut(self.n) {
            for (dz, d) in self.dz.iter_mut().zip(d) {
                *dz = d * rng.sample::<f64, _>(StandardNormal);
            }
            x.copy_from_slice(self.mean.as_slice());
            gemv(x, self.sigma, b, &self.dz, 1.0);
        }
        &self.population
    }

    /// Updates the distribution from the values of the last asked points (`values[k]` of
    /// column `k`).
    pub fn tell(&mut self, values: &[f64]) {
        assert_eq!(values.len(), self.lambda, "one value per asked point");
        let (n, nf) = (self.n, self.n as f64);
        // Unstable sort, ties by index: the order a stable sort gives, without its buffer.
        self.order
            .sort_unstable_by(|&a, &b| values[a].total_cmp(&values[b]).then(a.cmp(&b)));
        self.generation += 1;
        self.evaluations += self.lambda as u64;
        self.last_values.clear();
        self.last_values
            .extend(self.order.iter().map(|&k| values[k]));
        if self.last_values[0] < self.best.0 {
            self.best = (self.last_values[0], self.evaluations);
        }

        let population = self.population.as_slice();
        let steps = self.steps.as_mut_slice();
        for (y, &k) in steps.chunks_exact_mut(n).zip(&self.order) {
            let x = &population[k * n..(k + 1) * n];
            for ((y, x), m) in y.iter_mut().zip(x).zip(self.mean.as_slice()) {
                *y = (x - m) / self.sigma;
            }
        }
        let steps = self.steps.as_slice();
        let y_w = &mut self.y_w;
        y_w.fill(0.0);
        for (y, &w) in steps.chunks_exact(n).take(self.mu).zip(&self.weights) {
            axcpy(y_w, w, y, 1.0, 1.0);
        }
        axcpy(self.mean.as_mut_slice(), self.sigma, y_w, 1.0, 1.0);

        let cs = self.cs;
        let ps = self.ps.as_mut_slice();
        scale(ps, 1.0 - cs);
        let coefficient = (cs * (2.0 - cs) * self.mueff).sqrt();
        gemv(ps, coefficient, self.inv_sqrt_c.as_slice(), y_w, 1.0);
        let g = self.generation as f64;
        let ps_sq = self.ps.norm_squared() / (1.0 - (1.0 - cs).powf(2.0 * g));
        let hsig = ps_sq / nf - 1.0 < 1.0 + 4.0 / (nf + 1.0);
        let cc = self.cc;
        let pc = self.pc.as_mut_slice();
        scale(pc, 1.0 - cc);
        if hsig {
            let coefficient = (cc * (2.0 - cc) * self.mueff).sqrt();
            for (p, y) in pc.iter_mut().zip(y_w.iter()) {
                *p += y * coefficient;
            }
        }
        let c1a = self.c1 * (1.0 - if hsig { 0.0 } else { cc * (2.0 - cc) });
        // In place: C <- (1 - c1a - cmu sum w) C + c1 pc pc^T + cmu sum w°_i y_i y_i^T, the
        // negative weights rescaled by the Mahalanobis norms under the old C.
        let c = self.c.as_mut_slice();
        scale(c, 1.0 - c1a - self.cmu * self.weight_sum);
        ger(c, self.c1, pc, pc, 1.0);
        for (y, &w) in steps.chunks_exact(n).zip(&self.weights) {
            let w = if w >= 0.0 {
                w
            } else {
                gemv(
                    self.whitened.as_mut_slice(),
                    1.0,
                    self.inv_sqrt_c.as_slice(),
                    y,
                    0.0,
                );
                w * nf / (self.whitened.norm() + 1e-9).powi(2)
            };
            ger(c, self.cmu * w, y, y, 1.0);
        }

        let step = (cs / self.damps) * (self.ps.norm() / self.chi_n - 1.0);
        self.sigma *= step.min(1.0).exp();

        let gap = self.lambda as f64 / ((self.c1 + self.cmu) * nf * 10.0);
        if (self.evaluations - self.eigen_evaluations) as f64 > gap {
            self.decompose();
        }

        // Fitness histories (pycma's fit.hist, histbest, histmedian).
        let sorted = &self.last_values;
        self.hist.insert(0, sorted[0]);
        self.hist
            .truncate((10.0 + 30.0 * nf / self.lambda as f64).ceil() as usize);
        if self.generation.is_multiple_of(5) {
            let i = sorted.len() / 2;
            let median = if sorted.len() % 2 == 1 {
                sorted[i]
            } else {
                0.5 * (sorted[i - 1] + sorted[i])
            };
            self.hist_best.insert(0, sorted[0]);
            self.hist_median.insert(0, median);
        }
        if sorted[0] < sorted[(0.75 * sorted.len() as f64) as usize] {
            self.flat_generations = 0;
        } else {
            self.flat_generations += 1;
        }
    }

    /// `C = B D^2 B^T` by nalgebra's symmetric eigendecomposition, after symmetrizing `C` in
    /// place (`(C + C^T) / 2`); `C^{-1/2} = (B D^{-1}) B^T`.
    fn decompose(&mut self) {
        self.eigen_evaluations = self.evaluations;
        let n = self.n;
        for j in 0..n {
            for i in 0..j {
                let mean = (self.c[(i, j)] + self.c[(j, i)]) * 0.5;
                self.c[(i, j)] = mean;
                self.c[(j, i)] = mean;
            }
        }
        symmetric_eigen(&self.c, &mut self.b, &mut self.d);
        for d in self.d.iter_mut() {
            *d = d.max(f64::MIN_POSITIVE).sqrt();
        }
        self.b_over_d.copy_from(&self.b);
        let columns = self.b_over_d.as_mut_slice().chunks_exact_mut(n);
        for (column, d) in columns.zip(self.d.as_slice()) {
            for v in column {
                *v /= d;
            }
        }
        self.b.transpose_to(&mut self.b_transposed);
        self.inv_sqrt_c
            .gemm(1.0, &self.b_over_d, &self.b_transposed, 0.0);
    }

    /// The first termination criterion that holds, if any (checked after [`Descent::tell`]).
    pub fn stop(&self) -> Option<Termination> {
        let n = self.n;
        let nf = n as f64;
        let g = self.generation;
        if g == 0 {
            return None;
        }
        if g as f64 >= self.maxiter {
            return Some(Termination::MaxIter);
        }
        let sd = |j: usize| self.sigma * self.c[(j, j)].sqrt();
        if (0..n).map(sd).any(|s| s > self.sigma0 * 1e3) {
            return Some(Termination::TolFacUpX);
        }
        if (0..n).map(sd).all(|s| s < 1e-11)
            && self.pc.iter().all(|p| (self.sigma * p).abs() < 1e-11)
        {
            return Some(Termination::TolX);
        }
        let range = |v: &[f64]| {
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                - v.iter().copied().fold(f64::INFINITY, f64::min)
        };
        let hist_range = range(&self.hist);
        if range(&self.last_values) < 1e-11 && hist_range < 1e-11 {
            return Some(Termination::TolFun);
        }
        if self.hist.len() > 9 && hist_range < 1e-12 {
            return Some(Termination::TolFunHist);
        }
        let tolstagnation = (100.0 + 100.0 * nf.powf(1.5) / self.lambda as f64).floor();
        let l = (tolstagnation / 10.0).max(self.hist_best.len() as f64 / 10.0) as usize;
        if l as u64 <= g
            && g as f64 > nf * (5.0 + 100.0 / self.lambda as f64)
            && (self.evaluations - self.best.1) as f64 / self.lambda as f64 > tolstagnation / 2.0
            && self.hist_best.len() > 100
            && 2 * l < self.hist_best.len()
            && median(&self.hist_median[..l]) >= median(&self.hist_median[l..2 * l])
            && median(&self.hist_best[..l]) >= median(&self.hist_best[l..2 * l])
        {
            return Some(Termination::TolStagnation);
        }
        let d_max = self.d.max();
        if self.sigma / d_max > self.sigma0 * 1e20 {
            return Some(Termination::TolUpSigma);
        }
        if (0..n).any(|j| self.mean[j] == self.mean[j] + 0.2 * sd(j)) {
            return Some(Termination::NoEffectCoord);
        }
        let i = (g % n as u64) as usize;
        let scale = 0.1 * self.sigma * self.d[i];
        if (0..n).all(|j| self.mean[j] == self.mean[j] + self.b[(j, i)] * scale) {
            return Some(Termination::NoEffectAxis);
        }
        if d_max > 1e7 * self.d.min() {
            return Some(Termination::TolConditionCov);
        }
        if self.flat_generations > 1 {
            return Some(Termination::TolFlatFitness);
        }
        None
    }
}

/// The eigenvectors (the columns of `b`) and eigenvalues (`d`) of the symmetric `c` by
/// nalgebra's `SymmetricEigen`, for `n <= 8` on fixed-size (stack) matrices: the same generic
/// algorithm doing the same operations in the same order, so the same result to the bit, without
/// its heap allocations and dynamically sized loops (half its cost at `n = 6`).
fn symmetric_eigen(c: &DMatrix<f64>, b: &mut DMatrix<f64>, d: &mut DVector<f64>) {
    macro_rules! fixed {
        ($n:literal) => {{
            let c = SMatrix::<f64, $n, $n>::from_column_slice(c.as_slice());
            let eigen = SymmetricEigen::new(c);
            b.copy_from_slice(eigen.eigenvectors.as_slice());
            d.copy_from_slice(eigen.eigenvalues.as_slice());
        }};
    }
    match c.nrows() {
        2 => fixed!(2),
        3 => fixed!(3),
        4 => fixed!(4),
        5 => fixed!(5),
        6 => fixed!(6),
        7 => fixed!(7),
        8 => fixed!(8),
        _ => {
            let eigen = SymmetricEigen::new(c.clone());
            *b = eigen.eigenvectors;
            *d = eigen.eigenvalues;
        }
    }
}

// The vector operations of a generation, on nalgebra's column-major storage as slices: at
// `n = 6` its dynamically sized views and iterators cost more than the arithmetic. Each does
// exactly the operations of the nalgebra method it replaces, in its order (`Matrix::axcpy`,
// `gemv`, `ger`, `*=`), so the results are the same to the bit.

/// `y <- a x c + b y` (`y` not read when `b = 0`).
fn axcpy(y: &mut [f64], a: f64, x: &[f64], c: f64, b: f64) {
    debug_assert_eq!(y.len(), x.len());
    if b == 0.0 {
        for (y, x) in y.iter_mut().zip(x) {
            *y = a * x * c;
        }
    } else {
        for (y, x) in y.iter_mut().zip(x) {
            *y = a * x * c + b * *y;
        }
    }
}

/// `y <- alpha A x + beta y` for a column-major `A` with `y.len()` rows, column by column.
fn gemv(y: &mut [f64], alpha: f64, a: &[f64], x: &[f64], beta: f64) {
    debug_assert_eq!(a.len(), y.len() * x.len());
    for (j, (column, &xj)) in a.chunks_exact(y.len()).zip(x).enumerate() {
        axcpy(y, alpha, column, xj, if j == 0 { beta } else { 1.0 });
    }
}

/// `C <- alpha x y^T + beta C` for a column-major `C` with `x.len()` rows.
fn ger(c: &mut [f64], alpha: f64, x: &[f64], y: &[f64], beta: f64) {
    debug_assert_eq!(c.len(), x.len() * y.len());
    for (column, &yj) in c.chunks_exact_mut(x.len()).zip(y) {
        axcpy(column, alpha * yj, x, 1.0, beta);
    }
}

/// `v <- s v`.
fn scale(v: &mut [f64], s: f64) {
    for v in v {
        *v *= s;
    }
}

fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let i = v.len() / 2;
    if v.len() % 2 == 1 {
        v[i]
    } else {
        0.5 * (v[i - 1] + v[i])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// A random symmetric positive definite `n x n` matrix `A A^T + I`, `A` standard normal.
    fn covariance(n: usize, rng: &mut ChaCha8Rng) -> DMatrix<f64> {
        let a = DMatrix::from_fn(n, n, |_, _| rng.sample::<f64, _>(StandardNormal));
        &a * a.transpose() + DMatrix::identity(n, n)
    }

    #[test]
    fn fixed_size_eigen_is_nalgebras_dynamic_one_to_the_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for n in 1..=10 {
            for _ in 0..20 {
                let c = covariance(n, &mut rng);
                let reference = SymmetricEigen::new(c.clone());
                let (mut b, mut d) = (DMatrix::zeros(n, n), DVector::zeros(n));
                symmetric_eigen(&c, &mut b, &mut d);
                assert_eq!(b, reference.eigenvectors, "n = {n}");
                assert_eq!(d, reference.eigenvalues, "n = {n}");
            }
        }
    }

    #[test]
    fn slice_operations_are_nalgebras_to_the_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let mut normal = || rng.sample::<f64, _>(StandardNormal);
        for n in [1, 5, 6, 9] {
            let a = DMatrix::from_fn(n, n, |_, _| normal());
            let x = DVector::from_fn(n, |_, _| normal());
            let y0 = DVector::from_fn(n, |_, _| normal());
            let (alpha, beta) = (normal(), normal());
            for beta in [0.0, 1.0, beta] {
                let mut reference = y0.clone();
                reference.gemv(alpha, &a, &x, beta);
                let mut ours = y0.clone();
                gemv(ours.as_mut_slice(), alpha, a.as_slice(), x.as_slice(), beta);
                assert_eq!(ours, reference, "gemv, n = {n}, beta = {beta}");

                let mut reference = a.clone();
                reference.ger(alpha, &x, &y0, beta);
                let mut ours = a.clone();
                ger(
                    ours.as_mut_slice(),
                    alpha,
                    x.as_slice(),
                    y0.as_slice(),
                    beta,
                );
                assert_eq!(ours, reference, "ger, n = {n}, beta = {beta}");

                let mut reference = y0.clone();
                reference.axpy(alpha, &x, beta);
                let mut ours = y0.clone();
                axcpy(ours.as_mut_slice(), alpha, x.as_slice(), 1.0, beta);
                assert_eq!(ours, reference, "axpy, n = {n}, beta = {beta}");
            }
        }
    }
}
