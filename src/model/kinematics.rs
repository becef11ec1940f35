//! The position solution shared by every mechanism (eqs. 3–10, docs/model.md), in the form that natural
//! coordinates intend: no transcendental function per pose, only square roots.
//!
//! Every mechanism starts at the left arm `C1 = A1 + a_L (cos phi, sin phi)`, `phi = delta_i -
//! beta_L + 180` (eqs. 3–4), and ends at the right arm `C2`, read as `delta_o = wrap(atan2(C2 -
//! A2) - beta_R)` (eq. 10); what lies between (the chain of [`crate::model::mechanisms`]) is the
//! mechanism's own. A [`Linkage`](super::mechanism::Linkage) is a *built* linkage (docs/model.md#built-dimensions): each link has its own length,
//! and at a nominal design every pair is equal, so a tolerance study and an asymmetric linkage
//! need nothing more.
//!
//! The triangulation of eqs. 5–8 finds the point `X` at distance `r1` from `P1` and `r2` from `P2`,
//! on side `t` of the base `P1 -> P2`:
//!
//! ```text
//! s = |P2 - P1|,  l = (r1^2 + s^2 - r2^2) / (2 s),  h = t sqrt(r1^2 - l^2),
//! X = P1 + (l/s)(P2 - P1) + (h/s) R (P2 - P1),      R = [[0, -1], [1, 0]]
//! ```
//!
//! It is evaluated here through `alpha = l/s = 1/2 + (r1^2 - r2^2) / (2 s^2)` and
//! `gamma = h/s = t sqrt(r1^2/s^2 - alpha^2)`, which needs `s^2` but not `s`: one square root per
//! triangle. The assembly constraint of eq. 15, `g = l^2 - r1^2 = -s^2 (r1^2/s^2 - alpha^2)`, falls
//! out of the same numbers. A triangle that cannot close (`g > 0`) takes `h = 0` (docs/model.md), so the
//! pose stays finite and the penalty of eq. 13 acts.
//!
//! The transmission angle at each joint where a tie rod meets another link (the mechanism's
//! [`TransmissionJoint`]s; docs/model.md#transmission-joints) is the angle between the two links' lines, folded into
//! [0, 90] degrees: `mu = acos(|u.v| / (|u| |v|))`. At a rack joint the "link" is the normal of
//! the rack's axis, so a tie rod along the rack transmits best (90 degrees).
//!
//! This file holds the arithmetic and the vocabulary every chain is written in (the
//! triangulation, nodes, lengths, joints, poses side by side, angle helpers); the [`Linkage`]
//! type is declared with the mechanism trait whose chains read it ([`super::mechanism`]), and
//! its poses are solved in [`super::linkage`].
//!
//! [`Linkage`]: super::mechanism::Linkage

// Lane loops index several arrays in lockstep; iterators over one of them would hide that.
#![allow(clippy::needless_range_loop)]

use nalgebra::Vector2;

/// Smallest squared base length a triangulation divides by; a coincident base (`P1 = P2`) is
/// treated as a base of this length so that nothing is infinite or NaN.
pub const MIN_BASE_SQ: f64 = 1e-18;

/// Poses solved side by side in [`Linkage::poses`](super::mechanism::Linkage::poses) (the objective's precision points, 8 at a
/// time: one AVX-512 register, or two AVX2 ones, of `f64`).
pub const LANES: usize = 8;

/// Most assembly rows per pose of any mechanism (the six-bar's three triangles).
pub const MAX_ROWS: usize = 3;

/// Most transmission joints of any mechanism (four).
pub const MAX_JOINTS: usize = 4;

/// `R` of eqs. 5–8: rotation by +90 degrees.
#[inline(always)]
pub(crate) fn perp(v: Vector2<f64>) -> Vector2<f64> {
    Vector2::new(-v.y, v.x)
}

/// The triangulation of eqs. 5–8 (in the form of the module docs) for `L` triangles with the
/// same radii at once, without branches: the points `X` and their constraints `g = l^2 - r1^2`
/// (eq. 15).
#[inline(always)]
pub fn triangulate_lanes<const L: usize>(
    p1x: &[f64; L],
    p1y: &[f64; L],
    p2x: &[f64; L],
    p2y: &[f64; L],
    r1: f64,
    r2: f64,
    side: f64,
) -> ([f64; L], [f64; L], [f64; L]) {
    let r1_sq = r1 * r1;
    let half_spread = 0.5 * (r1_sq - r2 * r2);
    let mut x = [0.0; L];
    let mut y = [0.0; L];
    let mut g = [0.0; L];
    for l in 0..L {
        let vx = p2x[l] - p1x[l];
        let vy = p2y[l] - p1y[l];
        let base_sq = (vx * vx + vy * vy).max(MIN_BASE_SQ);
        let inv_base_sq = 1.0 / base_sq;
        let alpha = 0.5 + half_spread * inv_base_sq;
        let height_sq = r1_sq * inv_base_sq - alpha * alpha;
        // h = 0 where the triangle cannot close (docs/model.md); max() also maps a NaN to 0.
        let gamma = side * height_sq.max(0.0).sqrt();
        x[l] = p1x[l] + alpha * vx - gamma * vy;
        y[l] = p1y[l] + alpha * vy + gamma * vx;
        g[l] = -height_sq * base_sq;
    }
    (x, y, g)
}

/// A point of a linkage (docs/model.md), to name the ends of the links that meet at a joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Node {
    /// The left kingpin `A1 = (0, 0)`.
    LeftKingpin,
    /// `C1`, the left steering arm's end (eq. 3).
    C1,
    /// The six-bar's `D1`, the left tie rod's bellcrank end (eq. 6); the first middle node.
    D1,
    /// The six-bar's `D2`, the right tie rod's bellcrank end (eq. 7); the second middle node.
    D2,
    /// The rack's left ball joint `R1` (docs/model.md); the first middle node.
    R1,
    /// The rack's right ball joint `R2 = R1 + (r, 0)`; the second middle node.
    R2,
    /// A unit step along the rack's normal from `R1`: `R1 + (0, 1)`.
    AboveR1,
    /// A unit step along the rack's normal from `R2`: `R2 + (0, 1)`.
    AboveR2,
    /// `C2`, the right steering arm's end (eq. 8).
    C2,
    /// The six-bar's bellcrank pivot `B`.
    Pivot,
    /// The right kingpin `A2`.
    RightKingpin,
}

/// A length of a built linkage (docs/model.md#built-dimensions): each link on its own.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Length {
    /// Left steering arm `a_L`.
    ArmLeft,
    /// Right steering arm `a_R`.
    ArmRight,
    /// Left tie rod `b_L` (the four-bar's one tie rod).
    TieLeft,
    /// Right tie rod `b_R`.
    TieRight,
    /// Left bellcrank arm `c_L = |BD1|`.
    CrankLeft,
    /// Right bellcrank arm `c_R = |BD2|`.
    CrankRight,
    /// A unit length (the rack's normal).
    Unit,
}

/// A joint where a tie rod meets another link: its transmission angle is the angle between the
/// lines `at -> tie_rod_end` and `at -> link_end`, folded into [0, 90] degrees (docs/solvers.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TransmissionJoint {
    /// The joint's name (`C1`, `D1`, `R1`, ...).
    pub name: &'static str,
    /// The joint.
    pub at: Node,
    /// The other end of the tie rod.
    pub tie_rod_end: Node,
    /// The other end of the link the tie rod meets.
    pub link_end: Node,
    /// The tie rod's length.
    pub tie_rod: Length,
    /// The length of the link it meets.
    pub link: Length,
}

/// `L` poses side by side (the fields of [`Pose`](super::linkage::Pose), one array per coordinate).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Poses<const L: usize> {
    /// `C1` (eq. 3).
    pub c1x: [f64; L],
    /// `C1` (eq. 3).
    pub c1y: [f64; L],
    /// The first middle node (`D1` or `R1`; 0 for the four-bar).
    pub m1x: [f64; L],
    /// The first middle node.
    pub m1y: [f64; L],
    /// The second middle node (`D2` or `R2`; 0 for the four-bar).
    pub m2x: [f64; L],
    /// The second middle node.
    pub m2y: [f64; L],
    /// `C2` (eq. 8).
    pub c2x: [f64; L],
    /// `C2` (eq. 8).
    pub c2y: [f64; L],
    /// The assembly rows (eq. 15 and docs/model.md), each `<= 0` where its part closes; unused rows 0.
    pub g: [[f64; L]; MAX_ROWS],
}

/// Wraps an angle in degrees into (-180, 180].
pub fn wrap_deg(angle: f64) -> f64 {
    let wrapped = (angle + 180.0).rem_euclid(360.0) - 180.0;
    if wrapped <= -180.0 {
        wrapped + 360.0
    } else {
        wrapped
    }
}

/// Transmission angle between two lines through a joint, folded into [0, 90] degrees; 0 for a
/// degenerate (zero-length) direction.
pub fn line_angle_deg(u: Vector2<f64>, v: Vector2<f64>) -> f64 {
    let norms = (u.norm_squared() * v.norm_squared()).sqrt();
    if norms > 0.0 {
        (u.dot(&v).abs() / norms).min(1.0).acos().to_degrees()
    } else {
        0.0
    }
}
