//! The minimax objective: the largest structural error at the precision points (eq. 31) in
//! epigraph form (the `minimax` QP of the module docs) and its local run.

use nalgebra::DMatrix;

use super::{Refinement, Sqp};
use crate::model::kinematics::wrap_deg;
use crate::model::{Linkage, Objective, Vehicle};
use crate::solve::{Evaluator, FreeLinearization, Problem};

/// Smallest `|d f / d delta_o|` the angle gradient divides by.
const MIN_ANGLE_SLOPE: f64 = 1e-9;

impl Sqp {
    /// One minimax local run from where a least-squares run ended.
    pub(super) fn minimax_run(
        &self,
        evaluator: &mut Evaluator<'_>,
        start: Refinement,
    ) -> Refinement {
        let problem = evaluator.problem();
        let objective = problem.objective();
        let merit = structural_errors(problem, &start.z).map_or(f64::INFINITY, |e| max_abs(&e));
        if !merit.is_finite() || objective.breakdown(&problem.design(&start.z)).penalty > 0.0 {
            // It does not assemble: the structural error means nothing.
            return Refinement {
                merit: f64::INFINITY,
                ..start
            };
        }
        if evaluator.exhausted() {
            return Refinement { merit, ..start };
        }
        let lin = match start.lin {
            Some(lin) => lin,
            None => evaluator.linearize(&start.z),
        };
        let model = angle_model(problem, &start.z, &lin);
        let (mut refinement, state) = self.trust_region(
            evaluator,
            start.z,
            start.value,
            merit,
            (lin, model),
            |z, (lin, (eps, slopes)), radius, merit| {
                let u = self.minimax_step(problem, z, lin, eps, slopes, radius, merit)?;
                let n = u.len();
                let predicted_max = (0..eps.len())
                    .map(|k| (eps[k] + (0..n).map(|j| slopes[(k, j)] * u[j]).sum::<f64>()).abs())
                    .fold(0.0_f64, f64::max);
                Some((u, merit - predicted_max))
            },
            |trial, _| {
                if objective.breakdown(&problem.design(trial)).penalty > 0.0 {
                    f64::INFINITY
                } else {
                    structural_errors(problem, trial).map_or(f64::INFINITY, |e| max_abs(&e))
                }
            },
            |evaluator, z| {
                let lin = evaluator.linearize(z);
                let model = angle_model(problem, z, &lin);
                (lin, model)
            },
            false,
        );
        refinement.steps += start.steps;
        refinement.lin = state.map(|(lin, _)| lin);
        refinement
    }

    /// The minimax step `u` (scaled) at `z`, or `None` when the QP fails.
    #[allow(clippy::too_many_arguments)]
    fn minimax_step(
        &self,
        problem: &Problem,
        z: &[f64],
        lin: &FreeLinearization,
        eps: &[f64],
        slopes: &DMatrix<f64>,
        radius: f64,
        merit: f64,
    ) -> Option<Vec<f64>> {
        let n = z.len();
        let data = self.step_data(problem, z, lin, radius);
        // v = (u, t, sigma).
        let nv = n + 2;
        let mut p = DMatrix::zeros(nv, nv);
        for i in 0..n {
            p[(i, i)] = self.settings.regularization;
        }
        // t is priced at 1/M(z), so that the objective is of order one.
        let mut q = vec![0.0; nv];
        q[n] = 1.0 / merit.max(f64::MIN_POSITIVE);
        q[n + 1] = self.settings.slack_penalty;
        let mut extra = Vec::with_capacity(2 * eps.len());
        for k in 0..eps.len() {
            // eps_k + E_k S u <= t and -(eps_k + E_k S u) <= t.
            let mut plus = vec![0.0; nv];
            let mut minus = vec![0.0; nv];
            for j in 0..n {
                plus[j] = slopes[(k, j)];
                minus[j] = -slopes[(k, j)];
            }
            plus[n] = -1.0;
            minus[n] = -1.0;
            extra.push((plus, -eps[k]));
            extra.push((minus, eps[k]));
        }
        let v = self.solve_qp(&data, &p, &q, &extra)?;
        Some(v[..n].to_vec())
    }
}

/// `eps_k = delta_oA,k - delta_o,k` (eq. 31, degrees) at the precision points, or `None` when some
/// triangle does not close there (the angle would mean nothing).
fn structural_errors(problem: &Problem, z: &[f64]) -> Option<Vec<f64>> {
    let objective: &Objective = problem.objective();
    let vehicle = objective.vehicle();
    let x = problem.design(z);
    let linkage = Linkage::new(vehicle, &x, objective.configuration());
    objective
        .precision_deg()
        .iter()
        .map(|&inner| {
            let (s, c) = inner.to_radians().sin_cos();
            let pose = linkage.pose(s, c);
            pose.closes()
                .then(|| precision_error(vehicle, inner, linkage.outer_deg(&pose)).0)
        })
        .collect()
}

fn max_abs(values: &[f64]) -> f64 {
    values.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
}

/// `eps_k` (degrees; the pose's angle even where a triangle does not close) and the rows
/// `E_k S` of the linearized structural error in the scaled step: `E_k = -(180/pi) J_f,k /
/// (d f_k / d delta_o,k)` (eqs. 2 and 31).
/// The structural error at a precision point (degrees) and its derivative with respect to
/// `delta_o`, in the wheels of that turn as the metrics measure it (SPEC §3): for a left turn
/// (`delta_i >= 0`) `eps = delta_oA(delta_i) - delta_o` (eq. 31), so `d eps / d delta_o = -1`; for
/// a right-turn point (`delta_i < 0`) the right wheel is inner and the left wheel outer, so
/// `eps = A(-delta_o) + delta_i` with `A` the Ackermann outer angle of eq. 30, and
/// `d eps / d delta_o = -A'(-delta_o)`, `A'(t) = 1 / (sin^2 t + ((w/l) sin t + cos t)^2)`.
fn precision_error(vehicle: &Vehicle, inner_deg: f64, outer_deg: f64) -> (f64, f64) {
    if inner_deg >= 0.0 {
        let ackermann = vehicle
            .ackermann_outer_rad(inner_deg.to_radians())
            .to_degrees();
        (wrap_deg(ackermann - outer_deg), -1.0)
    } else {
        let right_inner = (-outer_deg).to_radians();
        let ackermann = vehicle.ackermann_outer_rad(right_inner).to_degrees();
        let (s, c) = right_inner.sin_cos();
        let k = vehicle.track_ratio();
        let slope = 1.0 / (s * s + (k * s + c) * (k * s + c));
        (wrap_deg(ackermann + inner_deg), -slope)
    }
}

fn angle_model(problem: &Problem, z: &[f64], lin: &FreeLinearization) -> (Vec<f64>, DMatrix<f64>) {
    let objective = problem.objective();
    let vehicle = objective.vehicle();
    let ratio = vehicle.track_ratio();
    let x = problem.design(z);
    let linkage = Linkage::new(vehicle, &x, objective.configuration());
    let ranges = Sqp::ranges(problem);
    let n = z.len();
    let precision = objective.precision_deg();
    let mut eps = Vec::with_capacity(precision.len());
    let mut slopes = DMatrix::zeros(precision.len(), n);
    for (k, &inner_deg) in precision.iter().enumerate() {
        let inner = inner_deg.to_radians();
        let (s, c) = inner.sin_cos();
        let pose = linkage.pose(s, c);
        let outer_deg = linkage.outer_deg(&pose);
        let outer = outer_deg.to_radians();
        let (error, derror_douter) = precision_error(vehicle, inner_deg, outer_deg);
        eps.push(error);
        // d f / d delta_o of eq. 2.
        let slope = -(inner - outer).cos() - ratio * s * outer.cos();
        let slope = if slope.abs() < MIN_ANGLE_SLOPE {
            MIN_ANGLE_SLOPE.copysign(slope)
        } else {
            slope
        };
        for j in 0..n {
            let dangle = lin.linearization.jacobian[(k, j)] / slope;
            slopes[(k, j)] = derror_douter * dangle.to_degrees() * ranges[j];
        }
    }
    (eps, slopes)
}
