//! A mechanism's chain `C1 -> C2` over intervals (docs/certify.md): the one thing `certify`
//! needs of a mechanism beyond its declaration.
//!
//! # The maths
//!
//! The triangulation of docs/model.md (eqs. 5–8, 15) over a [`Scalar`] `T` (an [`Interval`], or a
//! [`Dual`] that also encloses the gradient):
//!
//! ```text
//! tri(P1, P2, r1, r2, t):  v = P2 - P1,  S = max(|v|^2, 1e-18),
//!     alpha = 1/2 + (r1^2 - r2^2) / (2 S),  Q = r1^2 / S - alpha^2,
//!     X = P1 + alpha v + t sqrt(max(Q, 0)) R v,  g = -Q S
//! ```
//!
//! with `Q` also in Heron's product form (intersected: it does not cancel), and the last
//! triangle's arm direction by the law of cosines where it certainly closes ([`arm_direction`]).
//! A mechanism writes its chain once as a function generic over `T` and hands both
//! instantiations out through [`IntervalChain`] (a trait object cannot have a generic method);
//! `MechanismModel::interval_chain` returns it, `None` by default ("not supported").

use super::interval::Interval;
use super::interval_dual::{Dual, Scalar};
use super::kinematics::{Length, MIN_BASE_SQ};

/// A point of the plane over a scalar.
pub type Point<T> = (T, T);

/// A built linkage over a box: the lengths and the arm angles' sines and cosines.
#[derive(Debug, Clone, Copy)]
pub struct IntervalLinkage<T> {
    /// `a_L`.
    pub arm_left: T,
    /// `a_R`.
    pub arm_right: T,
    /// `b_L` (the left tie rod, or the four-bar's one).
    pub tie_left: T,
    /// `b_R`.
    pub tie_right: T,
    /// The bellcrank's arm `c` (both).
    pub crank: T,
    /// The bellcrank's base `d`.
    pub crank_base: T,
    /// The bellcrank pivot `B` (`(0, 0)` for a mechanism without one).
    pub pivot: Point<T>,
    /// The right kingpin `A2`.
    pub right_kingpin: Point<T>,
    /// The rack's length `r`.
    pub rack_length: T,
    /// The rack's height `h`.
    pub rack_height: T,
    /// `sin beta`.
    pub sin_beta: T,
    /// `cos beta`.
    pub cos_beta: T,
}

impl<T: Scalar> IntervalLinkage<T> {
    /// The value of a built length.
    pub fn length(&self, length: Length) -> T {
        match length {
            Length::ArmLeft => self.arm_left,
            Length::ArmRight => self.arm_right,
            Length::TieLeft => self.tie_left,
            Length::TieRight => self.tie_right,
            Length::CrankLeft | Length::CrankRight => self.crank,
            Length::Unit => T::point(1.0),
        }
    }

    /// Sets a built length (the adjustable tie rod's, at alignment).
    pub fn set_length(&mut self, length: Length, value: T) {
        match length {
            Length::ArmLeft => self.arm_left = value,
            Length::ArmRight => self.arm_right = value,
            Length::TieLeft => self.tie_left = value,
            Length::TieRight => self.tie_right = value,
            Length::CrankLeft | Length::CrankRight => self.crank = value,
            Length::Unit => {}
        }
    }
}

/// A pose over a box: the chain's nodes and assembly rows.
#[derive(Debug, Clone, Copy)]
pub struct IntervalPose<T> {
    /// `C1`.
    pub c1: Point<T>,
    /// The first middle node (`D1`, `R1`; unused for the four-bar).
    pub m1: Point<T>,
    /// The second middle node (`D2`, `R2`).
    pub m2: Point<T>,
    /// `C2`.
    pub c2: Point<T>,
    /// The assembly rows (unused ones 0).
    pub g: [T; 3],
    /// Where the last triangle certainly closes on the box: the unit vector along `C2 - A2` in
    /// the tighter form of [`arm_direction`].
    pub arm: Option<Point<T>>,
}

/// A mechanism's chain over intervals: from `C1` (at one input angle) to its nodes, its
/// assembly rows and, where the last triangle certainly closes, the arm direction at `A2`.
/// `sides` are the configuration's signs (unused ones 0). Implement both methods with one
/// generic function (the built-in mechanisms' files show how).
pub trait IntervalChain: Send + Sync {
    /// The pose over intervals.
    fn pose_interval(
        &self,
        linkage: &IntervalLinkage<Interval>,
        c1: Point<Interval>,
        sides: [f64; 3],
    ) -> IntervalPose<Interval>;

    /// The pose over duals (values and gradient enclosures).
    fn pose_dual(
        &self,
        linkage: &IntervalLinkage<Dual>,
        c1: Point<Dual>,
        sides: [f64; 3],
    ) -> IntervalPose<Dual>;
}

/// The scalars a chain is written over, each dispatching to its [`IntervalChain`] method.
pub trait ChainScalar: Scalar {
    /// The pose of `chain` over this scalar.
    fn pose_of(
        chain: &dyn IntervalChain,
        linkage: &IntervalLinkage<Self>,
        c1: Point<Self>,
        sides: [f64; 3],
    ) -> IntervalPose<Self>;
}

impl ChainScalar for Interval {
    fn pose_of(
        chain: &dyn IntervalChain,
        linkage: &IntervalLinkage<Interval>,
        c1: Point<Interval>,
        sides: [f64; 3],
    ) -> IntervalPose<Interval> {
        chain.pose_interval(linkage, c1, sides)
    }
}

impl ChainScalar for Dual {
    fn pose_of(
        chain: &dyn IntervalChain,
        linkage: &IntervalLinkage<Dual>,
        c1: Point<Dual>,
        sides: [f64; 3],
    ) -> IntervalPose<Dual> {
        chain.pose_dual(linkage, c1, sides)
    }
}

/// The last triangle of a chain, `C2 = tri(P, A2, r1, r2, t)` with `r2 = a_R`: the point, its
/// assembly row and, where it certainly closes, [`arm_direction`].
#[allow(clippy::type_complexity)]
pub fn last_triangle<T: Scalar>(
    p1: Point<T>,
    a2: Point<T>,
    r1: T,
    r2: T,
    side: f64,
) -> (Point<T>, T, Option<Point<T>>) {
    let (c2, g) = triangulate(p1, a2, r1, r2, side);
    let closes = (-g).value().lo > 0.0;
    (
        c2,
        g,
        closes
            .then(|| arm_direction(p1, a2, r1, r2, side))
            .flatten(),
    )
}

/// The unit vector along `C2 - A2` of a closing last triangle, without the cancellation of
/// `C2 - A2 = (l - s) u + h R u`: with `u = (A2 - P) / s`, `|C2 - A2| = r2` exactly, so
///
/// ```text
/// (C2 - A2) / r2 = c u + t sqrt(1 - c^2) R u,   c = (r1^2 - r2^2 - s^2) / (2 r2 s)
/// ```
///
/// (the law of cosines at `A2`); the same real function as the model's where the triangle
/// closes. `None` where the base may be shorter than the model's floor `MIN_BASE_SQ`.
pub fn arm_direction<T: Scalar>(
    p1: Point<T>,
    a2: Point<T>,
    r1: T,
    r2: T,
    side: f64,
) -> Option<Point<T>> {
    let vx = a2.0 - p1.0;
    let vy = a2.1 - p1.1;
    let base_sq = vx.sqr() + vy.sqr();
    if base_sq.value().lo <= MIN_BASE_SQ || r2.value().lo <= 0.0 {
        return None;
    }
    let base = base_sq.sqrt_pos();
    let ux = (vx / base).clamp_to(-1.0, 1.0);
    let uy = (vy / base).clamp_to(-1.0, 1.0);
    let c = ((r1.sqr() - r2.sqr() - base_sq) / (r2 * base).scale(2.0)).clamp_to(-1.0, 1.0);
    let s = (T::point(1.0) - c.sqr()).sqrt_pos().scale(side);
    Some((
        (c * ux - s * uy).clamp_to(-1.0, 1.0),
        (c * uy + s * ux).clamp_to(-1.0, 1.0),
    ))
}

/// The triangulation of the module docs over a scalar: the point and its assembly row.
pub fn triangulate<T: Scalar>(
    p1: Point<T>,
    p2: Point<T>,
    r1: T,
    r2: T,
    side: f64,
) -> (Point<T>, T) {
    let vx = p2.0 - p1.0;
    let vy = p2.1 - p1.1;
    let base_sq = (vx.sqr() + vy.sqr()).max_const(MIN_BASE_SQ);
    let r1_sq = r1.sqr();
    let alpha = T::point(0.5) + (r1_sq - r2.sqr()).scale(0.5) / base_sq;
    // Q = r1^2/S - alpha^2 cancels badly; the same real number in Heron's product form,
    // Q = ((r1 + r2)^2 - S) (S - (r1 - r2)^2) / (4 S^2), does not: both, intersected.
    let heron =
        ((r1 + r2).sqr() - base_sq) * (base_sq - (r1 - r2).sqr()) / base_sq.sqr().scale(4.0);
    let height_sq = (r1_sq / base_sq - alpha.sqr()).meet(heron);
    let gamma = height_sq.sqrt_pos().scale(side);
    let x = p1.0 + alpha * vx - gamma * vy;
    let y = p1.1 + alpha * vy + gamma * vx;
    ((x, y), -(height_sq * base_sq))
}
