//! The model in interval arithmetic (issue 30, docs/certify.md): enclosures, over a box of
//! designs and an interval of left-wheel angles, of every quantity the objective and the metrics
//! compute in `f64`.
//!
//! # The maths
//!
//! The chain is the one of docs/model.md, written once over a [`Scalar`] (an [`Interval`] for
//! the natural interval extension, a [`Dual`] for the same with an enclosure of the gradient):
//!
//! ```text
//! C1 = a_L (cos phi, sin phi),  cos phi = -(cos d cos b_L + sin d sin b_L),
//!                               sin phi = -(sin d cos b_L - cos d sin b_L)          (eqs. 3–4)
//! tri(P1, P2, r1, r2, t):  v = P2 - P1,  S = max(|v|^2, 1e-18),
//!     alpha = 1/2 + (r1^2 - r2^2) / (2 S),  Q = r1^2 / S - alpha^2,
//!     X = P1 + alpha v + t sqrt(max(Q, 0)) R v,  g = -Q S                           (eqs. 5–8, 15)
//! four_bar:    C2 = tri(C1, A2, b, a_R, t1)
//! rack_pinion: R1 = (C1x + t1 sqrt(max(b^2 - (h - C1y)^2, 0)), h),  g1 = (h - C1y)^2 - b^2,
//!              R2 = R1 + (r, 0),  C2 = tri(R2, A2, b, a_R, t2)
//! six_bar:     D1 = tri(C1, B, b, c, t1),  D2 = tri(D1, B, d, c, t2),  C2 = tri(D2, A2, b, a, t3)
//! (sin d_o, cos d_o) from u = (C2 - A2) / |C2 - A2| rotated by -beta_R                (eq. 10)
//! f = sin d_i cos d_o - cos d_i sin d_o - (w/l) sin d_i sin d_o                        (eq. 2)
//! F = sum_k f_k^2 + kappa (sum_k sum_j max(g_jk, 0)^2 + sum_k sum_j max(|cos mu_jk| - cos mu_min, 0)^2
//!                           + max(g_L, 0)^2)                                       (eqs. 12–15)
//! g_L = ((L - b) / b)^2 - 0.5^2   (under alignment, a rod with a design length b: its reach)
//! eps = delta_oA(d_i) - d_o,  delta_oA = atan2(sin d_i, (w/l) sin d_i + cos d_i)   (eqs. 30–31)
//! ```
//!
//! with `cos mu = (u . v) / (|tie rod| |link|)` from the built lengths at the mechanism's joints
//! (docs/model.md#transmission-joints) and, under `alignment = "toe"`, the adjustable tie rod set
//! to `L = |T - P(0)|`, `T = A2 + a_R (cos b_R, sin b_R)` (docs/model.md#alignment). Every
//! operation keeps the inclusion property ([`super::interval`]), so each function here encloses
//! the exact real value of the model's function, with the model's own `f64` constants (the sines
//! and cosines of the precision angles, `w/l`, `cos mu_min`), at every point of the box; the
//! `f64` model's value differs from that exact value by its rounding errors only.
//!
//! The chain from `C1` on is the mechanism's own ([`IntervalChain`], in its file under
//! `mechanisms/`, through `MechanismModel::interval_chain`): the built-in three have one; a
//! mechanism without one (the default) cannot be certified, and [`IntervalModel::new`] says so.
//! Both pivot readings, both turns, the floor and alignment are supported.

use super::alignment::{ALIGNMENT_REACH, Alignment};
use super::design::{BETA, Design, N_VARS};
use super::interval::Interval;
use super::interval_dual::{Dual, Scalar, mean_value};
use super::interval_pose::{ChainScalar, IntervalChain};
pub use super::interval_pose::{IntervalLinkage, IntervalPose, Point};
use super::kinematics::Node;
use super::mechanism::Mechanism;
use super::objective::Objective;
use super::vehicle::{Pivot, Vehicle};

/// A box of designs: one interval per entry of the union vector (a fixed or unused entry a
/// point).
pub type DesignBox = [Interval; N_VARS];

/// `F` and its parts over a box (eq. 12).
#[derive(Debug, Clone, Copy)]
pub struct Parts<T> {
    /// `F = ackermann + kappa penalty`.
    pub objective: T,
    /// `sum_k f_k^2`.
    pub ackermann: T,
    /// `P` (with the floor's terms).
    pub penalty: T,
}

/// What [`IntervalModel::at`] encloses at one angle interval.
#[derive(Debug, Clone, PartialEq)]
pub struct AtAngle {
    /// The mechanism's assembly rows.
    pub rows: Vec<Interval>,
    /// The floor's terms, one per joint (none without a floor).
    pub floor: Vec<Interval>,
    /// `delta_o` (degrees).
    pub outer_deg: Interval,
}

/// The objective's problem in interval arithmetic (module docs).
#[derive(Debug, Clone)]
pub struct IntervalModel {
    mechanism: Mechanism,
    vehicle: Vehicle,
    sides: [f64; 3],
    alignment: Alignment,
    precision: Vec<(f64, f64)>,
    track_ratio: f64,
    kappa: f64,
    cos_limit: Option<f64>,
    /// The variable of the rod's design length where the alignment's reach row applies
    /// ([`Objective::reach_variable`]).
    reach_variable: Option<usize>,
}

impl IntervalModel {
    /// The interval model of an objective; an error for a mechanism without an interval chain.
    pub fn new(objective: &Objective) -> Result<IntervalModel, String> {
        let mechanism = objective.mechanism();
        if mechanism.model().interval_chain().is_none() {
            return Err(format!(
                "the mechanism {} has no interval chain (MechanismModel::interval_chain)",
                mechanism.name()
            ));
        }
        let settings = objective.settings();
        Ok(IntervalModel {
            mechanism,
            vehicle: *objective.vehicle(),
            sides: objective.configuration().factors(),
            alignment: settings.alignment,
            // The objective's own constants, computed as it computes them.
            precision: objective
                .precision_deg()
                .iter()
                .map(|d| d.to_radians().sin_cos())
                .collect(),
            track_ratio: objective.vehicle().track_ratio(),
            kappa: objective.kappa(),
            cos_limit: settings
                .min_transmission_deg
                .map(|deg| deg.to_radians().cos()),
            reach_variable: objective.reach_variable(),
        })
    }

    /// The mechanism.
    pub fn mechanism(&self) -> Mechanism {
        self.mechanism
    }

    /// The vehicle.
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// The precision points' `(sin, cos)`.
    pub fn precision(&self) -> &[(f64, f64)] {
        &self.precision
    }

    /// The transmission floor's `cos mu_min`, if any.
    pub fn cos_limit(&self) -> Option<f64> {
        self.cos_limit
    }

    /// The box of designs as [`Dual`] scalars (each entry a variable).
    pub fn duals(x: &DesignBox) -> [Dual; N_VARS] {
        std::array::from_fn(|i| Dual::variable(x[i], i))
    }

    /// The built linkage over the box (alignment included).
    pub fn linkage<T: ChainScalar>(&self, x: &[T; N_VARS]) -> IntervalLinkage<T> {
        let (sin_beta, cos_beta) = x[BETA].sin_cos_deg();
        let half_track = T::point(0.5 * self.vehicle.track);
        // As `Vehicle::pivot_point` (docs/model.md), for a mechanism with the bellcrank pivot.
        let pivot = match (self.mechanism.uses_pivot(), self.vehicle.pivot) {
            (true, Pivot::Offset) => (half_track + x[4], T::point(self.vehicle.pivot_y)),
            (true, Pivot::ForeAft) => (half_track, x[4]),
            (false, _) => (T::point(0.0), T::point(0.0)),
        };
        let mut linkage = IntervalLinkage {
            arm_left: x[0],
            arm_right: x[0],
            tie_left: x[1],
            tie_right: x[1],
            crank: x[2],
            crank_base: x[3],
            pivot,
            right_kingpin: self.right_kingpin(),
            rack_length: x[6],
            rack_height: x[7],
            sin_beta,
            cos_beta,
        };
        if self.alignment == Alignment::Toe {
            let rod = self.mechanism.adjustable_tie_rod();
            let straight = self.pose(&linkage, T::point(0.0), T::point(1.0));
            let p = self.node(&linkage, &straight, rod.fixed_end);
            let a2 = self.right_kingpin::<T>();
            let tx = a2.0 + linkage.arm_right * cos_beta;
            let ty = a2.1 + linkage.arm_right * sin_beta;
            let length = ((tx - p.0).sqr() + (ty - p.1).sqr()).sqrt_pos();
            linkage.set_length(rod.length, length);
        }
        linkage
    }

    fn right_kingpin<T: ChainScalar>(&self) -> Point<T> {
        let a2 = self.vehicle.right_kingpin();
        (T::point(a2.x), T::point(a2.y))
    }

    /// The position of a node in a pose.
    pub fn node<T: ChainScalar>(
        &self,
        linkage: &IntervalLinkage<T>,
        pose: &IntervalPose<T>,
        node: Node,
    ) -> Point<T> {
        let one = T::point(1.0);
        match node {
            Node::LeftKingpin => (T::point(0.0), T::point(0.0)),
            Node::C1 => pose.c1,
            Node::D1 | Node::R1 => pose.m1,
            Node::D2 | Node::R2 => pose.m2,
            Node::AboveR1 => (pose.m1.0, pose.m1.1 + one),
            Node::AboveR2 => (pose.m2.0, pose.m2.1 + one),
            Node::C2 => pose.c2,
            Node::Pivot => linkage.pivot,
            Node::RightKingpin => self.right_kingpin(),
        }
    }

    /// The mechanism's interval chain (checked at [`IntervalModel::new`]).
    fn chain(&self) -> &'static dyn IntervalChain {
        self.mechanism
            .model()
            .interval_chain()
            .expect("IntervalModel::new checked the interval chain")
    }

    /// The pose at the left-wheel angle of sine `s` and cosine `c` (eqs. 3–8): `C1` here, the
    /// rest by the mechanism's [`IntervalChain`].
    pub fn pose<T: ChainScalar>(&self, l: &IntervalLinkage<T>, s: T, c: T) -> IntervalPose<T> {
        let cos_phi = -(c * l.cos_beta + s * l.sin_beta);
        let sin_phi = -(s * l.cos_beta - c * l.sin_beta);
        let c1 = (l.arm_left * cos_phi, l.arm_left * sin_phi);
        T::pose_of(self.chain(), l, c1, self.sides)
    }

    /// `(sin delta_o, cos delta_o)` off the unit vector along `C2 - A2` (eq. 10); a degenerate
    /// arm reads as the angle 0 there, as the model's does, which `[-1, 1]` holds.
    pub fn outer_sin_cos<T: ChainScalar>(
        &self,
        l: &IntervalLinkage<T>,
        pose: &IntervalPose<T>,
    ) -> (T, T) {
        let a2 = self.right_kingpin::<T>();
        let ux = pose.c2.0 - a2.0;
        let uy = pose.c2.1 - a2.1;
        let norm = (ux.sqr() + uy.sqr()).sqrt_pos();
        let mut cos_theta = (ux / norm).clamp_to(-1.0, 1.0);
        let mut sin_theta = (uy / norm).clamp_to(-1.0, 1.0);
        if let Some((c, s)) = pose.arm {
            cos_theta = cos_theta.meet(c);
            sin_theta = sin_theta.meet(s);
        }
        let sin_outer = sin_theta * l.cos_beta - cos_theta * l.sin_beta;
        let cos_outer = cos_theta * l.cos_beta + sin_theta * l.sin_beta;
        (sin_outer.clamp_to(-1.0, 1.0), cos_outer.clamp_to(-1.0, 1.0))
    }

    /// The residual of eq. 2 at an input of sine `s` and cosine `c`, given the output's.
    pub fn residual<T: ChainScalar>(&self, s: T, c: T, sin_outer: T, cos_outer: T) -> T {
        s * cos_outer - c * sin_outer - (s * sin_outer).scale(self.track_ratio)
    }

    /// `cos mu = u . v / (|tie rod| |link|)` at each of the mechanism's joints, from the built
    /// lengths (the objective's floor, docs/model.md#transmission-joints).
    pub fn transmission_cosines<T: ChainScalar>(
        &self,
        l: &IntervalLinkage<T>,
        pose: &IntervalPose<T>,
    ) -> Vec<T> {
        self.mechanism
            .joints()
            .iter()
            .map(|joint| {
                let at = self.node(l, pose, joint.at);
                let u = self.node(l, pose, joint.tie_rod_end);
                let v = self.node(l, pose, joint.link_end);
                let dot = (u.0 - at.0) * (v.0 - at.0) + (u.1 - at.1) * (v.1 - at.1);
                let lengths =
                    (l.length(joint.tie_rod) * l.length(joint.link)).max_const(f64::MIN_POSITIVE);
                dot / lengths
            })
            .collect()
    }

    /// `F`, `sum f_k^2` and `P` over the box (eqs. 12–15): the sums in point order.
    pub fn parts<T: ChainScalar>(&self, x: &[T; N_VARS]) -> Parts<T> {
        let l = self.linkage(x);
        let rows = self.mechanism.constraint_rows();
        let mut ackermann = T::point(0.0);
        let mut penalty = T::point(0.0);
        for &(s, c) in &self.precision {
            let (s, c) = (T::point(s), T::point(c));
            let pose = self.pose(&l, s, c);
            let (so, co) = self.outer_sin_cos(&l, &pose);
            ackermann = ackermann + self.residual(s, c, so, co).sqr();
            for g in pose.g.iter().take(rows) {
                penalty = penalty + g.pos_sq();
            }
            if let Some(limit) = self.cos_limit {
                for cos_mu in self.transmission_cosines(&l, &pose) {
                    penalty = penalty + cos_mu.floor_sq(limit);
                }
            }
        }
        if let Some(g) = self.reach_row(&l, x) {
            penalty = penalty + g.pos_sq();
        }
        Parts {
            objective: ackermann + penalty.scale(self.kappa),
            ackermann,
            penalty,
        }
    }

    /// The alignment's reach row `g_L = ((L - b) / b)^2 - R^2` of the linkage of `x`
    /// ([`crate::model::alignment::reach_row`]), where the objective has one.
    fn reach_row<T: ChainScalar>(&self, l: &IntervalLinkage<T>, x: &[T; N_VARS]) -> Option<T> {
        self.reach_variable.map(|i| {
            let rod = self.mechanism.adjustable_tie_rod();
            let relative = (l.length(rod.length) - x[i]) / x[i];
            relative.sqr() - T::point(ALIGNMENT_REACH * ALIGNMENT_REACH)
        })
    }

    /// The residuals `f_k` of eq. 2 at the precision points over the box.
    pub fn residuals(&self, x: &DesignBox) -> Vec<Interval> {
        let l = self.linkage(x);
        self.precision
            .iter()
            .map(|&(s, c)| {
                let (s, c) = (Interval::point(s), Interval::point(c));
                let pose = self.pose(&l, s, c);
                let (so, co) = self.outer_sin_cos(&l, &pose);
                self.residual(s, c, so, co)
            })
            .collect()
    }

    /// An enclosure of `F` over the box (docs/certify.md): each residual, assembly row and
    /// transmission cosine enclosed by its natural extension intersected with its mean-value
    /// form about the box's midpoint `m`, squared and summed; intersected with the mean-value
    /// form of `F` itself. Also the enclosure of `F`'s gradient over the box.
    pub fn objective_enclosure(&self, x: &DesignBox) -> (Interval, [Interval; N_VARS]) {
        let mid: Design = x.map(|i| i.mid());
        let duals = Self::duals(x);
        let points = mid.map(Interval::point);
        let (ld, lm) = (self.linkage(&duals), self.linkage(&points));
        let centred = |d: Dual, m: Interval| d.v.meet(mean_value(m, &d.g, x, &mid));
        let rows = self.mechanism.constraint_rows();
        let zero = Interval::point(0.0);
        let (mut ack, mut pen) = (zero, zero);
        let (mut ack_d, mut pen_d) = (Dual::point(0.0), Dual::point(0.0));
        let (mut ack_m, mut pen_m) = (zero, zero);
        for &(s, c) in &self.precision {
            let (pd, pm) = (
                self.pose(&ld, Dual::point(s), Dual::point(c)),
                self.pose(&lm, Interval::point(s), Interval::point(c)),
            );
            let (sod, cod) = self.outer_sin_cos(&ld, &pd);
            let (som, com) = self.outer_sin_cos(&lm, &pm);
            let fd = self.residual(Dual::point(s), Dual::point(c), sod, cod);
            let fm = self.residual(Interval::point(s), Interval::point(c), som, com);
            ack = ack + centred(fd, fm).sqr();
            ack_d = ack_d + fd.sqr();
            ack_m = ack_m + fm.sqr();
            for j in 0..rows {
                pen = pen + centred(pd.g[j], pm.g[j]).pos_sq();
                pen_d = pen_d + pd.g[j].pos_sq();
                pen_m = pen_m + pm.g[j].pos_sq();
            }
            if let Some(limit) = self.cos_limit {
                let cd = self.transmission_cosines(&ld, &pd);
                let cm = self.transmission_cosines(&lm, &pm);
                for (d, m) in cd.into_iter().zip(cm) {
                    pen = pen + Scalar::floor_sq(centred(d, m), limit);
                    pen_d = pen_d + d.floor_sq(limit);
                    pen_m = pen_m + m.floor_sq(limit);
                }
            }
        }
        if let (Some(d), Some(m)) = (self.reach_row(&ld, &duals), self.reach_row(&lm, &points)) {
            pen = pen + centred(d, m).pos_sq();
            pen_d = pen_d + d.pos_sq();
            pen_m = pen_m + m.pos_sq();
        }
        let kappa = Interval::point(self.kappa);
        let natural = ack + kappa * pen;
        let f_d = ack_d + pen_d.scale(self.kappa);
        let form = mean_value(ack_m + kappa * pen_m, &f_d.g, x, &mid);
        (natural.meet(f_d.v).meet(form), f_d.g)
    }

    /// The pose, the output's sine and cosine and the input's at a left-wheel angle interval
    /// (degrees).
    fn at_angle(
        &self,
        x: &DesignBox,
        delta_deg: Interval,
    ) -> (
        IntervalLinkage<Interval>,
        IntervalPose<Interval>,
        Interval,
        Interval,
    ) {
        let l = self.linkage(x);
        let (s, c) = delta_deg.sin_cos_deg();
        let pose = self.pose(&l, s, c);
        let (so, co) = self.outer_sin_cos(&l, &pose);
        (l, pose, so, co)
    }

    /// The assembly rows (the mechanism's), the floor's terms `|cos mu| - cos mu_min` (none
    /// without a floor) and `delta_o` (degrees) over the box at a left-wheel angle interval: one
    /// pose for all three.
    pub fn at(&self, x: &DesignBox, delta_deg: Interval) -> AtAngle {
        let (l, pose, so, co) = self.at_angle(x, delta_deg);
        let floor = match self.cos_limit {
            Some(limit) => self
                .transmission_cosines(&l, &pose)
                .into_iter()
                .map(|c| c.abs() - Interval::point(limit))
                .collect(),
            None => Vec::new(),
        };
        AtAngle {
            rows: pose.g[..self.mechanism.constraint_rows()].to_vec(),
            floor,
            outer_deg: angle_deg(so, co),
        }
    }

    /// The left-turn structural error of eq. 31 from an enclosure of `delta_o` (degrees).
    pub fn error_of(&self, delta_deg: Interval, outer_deg: Interval) -> Interval {
        let error = self.ackermann_deg(delta_deg) - outer_deg;
        // The model wraps the difference into (-180, 180]; where that may move it, any value of
        // the range.
        if error.lo <= -180.0 || error.hi > 180.0 {
            Interval::new(-180.0, 180.0)
        } else {
            error
        }
    }

    /// The assembly rows over the box at a left-wheel angle interval (unused rows 0).
    pub fn rows(&self, x: &DesignBox, delta_deg: Interval) -> [Interval; 3] {
        self.at_angle(x, delta_deg).1.g
    }

    /// The floor's `|cos mu| - cos mu_min` at each joint, over the box at a left-wheel angle
    /// interval (empty without a floor).
    pub fn floor_terms(&self, x: &DesignBox, delta_deg: Interval) -> Vec<Interval> {
        let Some(limit) = self.cos_limit else {
            return Vec::new();
        };
        let (l, pose, ..) = self.at_angle(x, delta_deg);
        self.transmission_cosines(&l, &pose)
            .into_iter()
            .map(|c| c.abs() - Interval::point(limit))
            .collect()
    }

    /// `delta_o` (degrees, in (-180, 180]) over the box at a left-wheel angle interval (eq. 10).
    pub fn outer_deg(&self, x: &DesignBox, delta_deg: Interval) -> Interval {
        let (_, _, so, co) = self.at_angle(x, delta_deg);
        angle_deg(so, co)
    }

    /// The left-turn structural error `eps = delta_oA(delta_i) - delta_o` (eq. 31, degrees) over
    /// the box at a left-wheel angle interval.
    pub fn error_deg(&self, x: &DesignBox, delta_deg: Interval) -> Interval {
        self.error_of(delta_deg, self.outer_deg(x, delta_deg))
    }

    /// The Ackermann outer angle of eq. 30 (degrees) at an inner-angle interval (degrees).
    pub fn ackermann_deg(&self, inner_deg: Interval) -> Interval {
        let (s, c) = inner_deg.sin_cos_deg();
        s.atan2(s * Interval::point(self.track_ratio) + c)
            .to_degrees()
    }

    /// The transmission angles (degrees, in [0, 90]) at the mechanism's joints from the actual
    /// directions of the links (the metrics' `Pose::transmission_angles_deg`), over the box at a
    /// left-wheel angle interval.
    pub fn transmission_deg(&self, x: &DesignBox, delta_deg: Interval) -> Vec<Interval> {
        let (l, pose, ..) = self.at_angle(x, delta_deg);
        self.mechanism
            .joints()
            .iter()
            .map(|joint| {
                let at = self.node(&l, &pose, joint.at);
                let u = self.node(&l, &pose, joint.tie_rod_end);
                let v = self.node(&l, &pose, joint.link_end);
                let (ux, uy, vx, vy) = (u.0 - at.0, u.1 - at.1, v.0 - at.0, v.1 - at.1);
                let norms = ((ux.sqr() + uy.sqr()) * (vx.sqr() + vy.sqr())).sqrt_pos();
                let ratio = ((ux * vx + uy * vy).abs() / norms).clamp_to(0.0, 1.0);
                let angle = Interval::new(ratio.lo, ratio.hi.min(1.0))
                    .acos()
                    .to_degrees()
                    .intersect(Interval::new(0.0, 90.0));
                // A degenerate direction reads 0.
                if norms.lo <= 0.0 {
                    angle.hull(Interval::point(0.0))
                } else {
                    angle
                }
            })
            .collect()
    }
}

/// `atan2(s, c)` in degrees, in `[-180, 180]` (a box that meets the branch cut is the whole
/// range; the model's wrap into (-180, 180] stays inside).
fn angle_deg(s: Interval, c: Interval) -> Interval {
    let angle = s.atan2(c).to_degrees();
    if angle.lo <= -180.0 || angle.hi > 180.0 {
        Interval::new(-180.0, 180.0).hull(angle)
    } else {
        angle
    }
}
