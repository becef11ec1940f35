//! Exact first derivatives of the position solution, by forward propagation through the chain
//! (eqs. 3–10), with respect to any parameter vector `p` of `P` entries: the design variables
//! (`P = N_VARS`, for the objective's Jacobian) or a mechanism's built dimensions (docs/model.md#built-dimensions).
//!
//! Every length of a [`Linkage`](super::mechanism::Linkage) is one parameter (its derivative a unit row of its index,
//! [`Seeds`]), the pivot `B` a 2 x P block, so the same chain serves both spaces, and in the design
//! space the arithmetic is the one a design-indexed chain does: the same bits.
//!
//! Eqs. 5–8 with their derivatives, `v = P2 - P1`, `S = |v|^2`:
//!
//! ```text
//! alpha = 1/2 + (r1^2 - r2^2) / (2S)      d alpha = (r1 dr1 - r2 dr2)/S - (r1^2 - r2^2) dS / (2 S^2)
//! Q = r1^2/S - alpha^2                     dQ = 2 r1 dr1 / S - r1^2 dS / S^2 - 2 alpha d alpha
//! gamma = t sqrt(Q)                        d gamma = dQ / (2 gamma)
//! X = P1 + alpha v + gamma R v             dX = dP1 + v d alpha + alpha dv + R v d gamma + gamma R dv
//! g = l^2 - r1^2 = -Q S                    dg = -(S dQ + Q dS)
//! ```
//!
//! where `dS = 2 v^T dv`. At a triangle that does not close, `gamma = 0` and `d gamma = 0`.

// Lane loops index several arrays in lockstep; iterators over one of them would hide that.
#![allow(clippy::needless_range_loop)]

use nalgebra::{RowSVector, SMatrix, Vector2};

use super::design::{BETA, N_VARS};
use super::kinematics::{Length, MAX_ROWS, MIN_BASE_SQ, Node, perp};
use super::vehicle::Vehicle;

/// Parameters of the design-space chain: the union design vector and, at [`SOLVED_ROD`], the
/// adjustable tie rod's length as its own parameter, so that under alignment the chain's
/// derivatives with respect to the rod fold into the design's by the chain rule
/// (docs/model.md#alignment). Without alignment that column stays 0 and the design columns are
/// the very numbers an `N_VARS`-parameter chain computes: the arithmetic is column by column.
pub const PARAMS: usize = N_VARS + 1;

/// The parameter index of the adjustable tie rod's solved length (see [`PARAMS`]).
pub const SOLVED_ROD: usize = N_VARS;

/// A gradient row with respect to the `P` parameters.
pub type Gradient<const P: usize> = RowSVector<f64, P>;

/// A point of the linkage with its derivatives `d point / d p` (2 x P).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TangentPoint<const P: usize> {
    /// The point.
    pub value: Vector2<f64>,
    /// Its derivative with respect to the parameters (angles in degrees).
    pub grad: SMatrix<f64, 2, P>,
}

impl<const P: usize> TangentPoint<P> {
    /// A point that does not move with the parameters.
    pub fn constant(value: Vector2<f64>) -> TangentPoint<P> {
        TangentPoint {
            value,
            grad: SMatrix::zeros(),
        }
    }
}

/// The unit row of parameter `index`.
pub fn unit_row<const P: usize>(index: usize) -> Gradient<P> {
    let mut row = Gradient::<P>::zeros();
    row[index] = 1.0;
    row
}

/// Which parameter each quantity of a [`Linkage`](super::mechanism::Linkage) is (its derivative a unit row), and the pivot's
/// derivative.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Seeds<const P: usize> {
    /// Index of `a_L`.
    pub arm_left: usize,
    /// Index of `a_R`.
    pub arm_right: usize,
    /// Index of `b_L`.
    pub tie_left: usize,
    /// Index of `b_R`.
    pub tie_right: usize,
    /// Index of `c_L`.
    pub crank_left: usize,
    /// Index of `c_R`.
    pub crank_right: usize,
    /// Index of `d`.
    pub crank_base: usize,
    /// Index of the rack length `r`.
    pub rack_length: usize,
    /// Index of the rack height `h`.
    pub rack_height: usize,
    /// Index of `beta_L` (degrees).
    pub beta_left: usize,
    /// Index of `beta_R` (degrees).
    pub beta_right: usize,
    /// `d B / d p`.
    pub pivot: SMatrix<f64, 2, P>,
}

impl Seeds<PARAMS> {
    /// The design variables `[a, b, c, d, e, beta, r, h]` as parameters: each pair of built links
    /// is one variable, the pivot moves along [`Vehicle::pivot_direction`] with `e`.
    pub fn design(vehicle: &Vehicle) -> Seeds<PARAMS> {
        Seeds {
            arm_left: 0,
            arm_right: 0,
            tie_left: 1,
            tie_right: 1,
            crank_left: 2,
            crank_right: 2,
            crank_base: 3,
            rack_length: 6,
            rack_height: 7,
            beta_left: BETA,
            beta_right: BETA,
            pivot: vehicle.pivot_direction() * unit_row::<PARAMS>(4),
        }
    }

    /// [`Seeds::design`] with the length `rod` (the adjustable tie rod) as the parameter
    /// [`SOLVED_ROD`] of its own.
    pub fn aligned(vehicle: &Vehicle, rod: Length) -> Seeds<PARAMS> {
        let mut seeds = Seeds::design(vehicle);
        match rod {
            Length::ArmLeft => seeds.arm_left = SOLVED_ROD,
            Length::ArmRight => seeds.arm_right = SOLVED_ROD,
            Length::TieLeft => seeds.tie_left = SOLVED_ROD,
            Length::TieRight => seeds.tie_right = SOLVED_ROD,
            Length::CrankLeft => seeds.crank_left = SOLVED_ROD,
            Length::CrankRight => seeds.crank_right = SOLVED_ROD,
            Length::Unit => {}
        }
        seeds
    }
}

impl<const P: usize> Seeds<P> {
    /// The index of a length (`None` for the unit length).
    pub fn length(&self, length: Length) -> Option<usize> {
        match length {
            Length::ArmLeft => Some(self.arm_left),
            Length::ArmRight => Some(self.arm_right),
            Length::TieLeft => Some(self.tie_left),
            Length::TieRight => Some(self.tie_right),
            Length::CrankLeft => Some(self.crank_left),
            Length::CrankRight => Some(self.crank_right),
            Length::Unit => None,
        }
    }
}

/// A pose with its derivatives: the nodes of [`super::linkage::Pose`] and the assembly rows
/// with their gradients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TangentPose<const P: usize> {
    /// `C1`.
    pub c1: TangentPoint<P>,
    /// The first middle node (`D1`, `R1`; constant 0 for the four-bar).
    pub m1: TangentPoint<P>,
    /// The second middle node (`D2`, `R2`).
    pub m2: TangentPoint<P>,
    /// `C2`.
    pub c2: TangentPoint<P>,
    /// The assembly rows and their gradients (unused rows 0).
    pub rows: [(f64, Gradient<P>); MAX_ROWS],
    /// The pivot `B` (constant 0 outside the six-bar).
    pub pivot: TangentPoint<P>,
    /// The right kingpin `A2`.
    pub right_kingpin: TangentPoint<P>,
}

impl<const P: usize> TangentPose<P> {
    /// A node with its derivative; a point above a rack joint is the joint moved by `(0, 1)`.
    pub fn node(&self, node: Node) -> TangentPoint<P> {
        let above = |p: &TangentPoint<P>| TangentPoint {
            value: p.value + Vector2::new(0.0, 1.0),
            grad: p.grad,
        };
        match node {
            Node::LeftKingpin => TangentPoint::constant(Vector2::zeros()),
            Node::C1 => self.c1,
            Node::D1 | Node::R1 => self.m1,
            Node::D2 | Node::R2 => self.m2,
            Node::AboveR1 => above(&self.m1),
            Node::AboveR2 => above(&self.m2),
            Node::C2 => self.c2,
            Node::Pivot => self.pivot,
            Node::RightKingpin => self.right_kingpin,
        }
    }
}

/// Eqs. 5–8 with their derivatives (module docs): the point at `r1` from `p1` and `r2` from `p2`
/// on side `side`, its constraint `g` and `dg`. Each radius comes with its parameter index.
#[inline(always)]
pub fn triangulate_tangent<const P: usize>(
    p1: &TangentPoint<P>,
    p2: &TangentPoint<P>,
    (r1, r1_index): (f64, usize),
    (r2, r2_index): (f64, usize),
    side: f64,
) -> (TangentPoint<P>, f64, Gradient<P>) {
    let base = p2.value - p1.value;
    let (vx, vy) = (base.x, base.y);
    let dvx: [f64; P] = std::array::from_fn(|j| p2.grad[(0, j)] - p1.grad[(0, j)]);
    let dvy: [f64; P] = std::array::from_fn(|j| p2.grad[(1, j)] - p1.grad[(1, j)]);
    let raw_sq = vx * vx + vy * vy;
    let clamped = raw_sq <= MIN_BASE_SQ;
    let base_sq = if clamped { MIN_BASE_SQ } else { raw_sq };
    let dbase_sq: [f64; P] = std::array::from_fn(|j| {
        if clamped {
            0.0
        } else {
            2.0 * (vx * dvx[j] + vy * dvy[j])
        }
    });
    let inv = 1.0 / base_sq;
    let r1_sq = r1 * r1;
    let half_spread = 0.5 * (r1_sq - r2 * r2);
    let alpha = 0.5 + half_spread * inv;
    // The radii are parameters, so their gradients are unit vectors.
    let mut dalpha: [f64; P] = std::array::from_fn(|j| -(half_spread * inv * inv) * dbase_sq[j]);
    dalpha[r1_index] += r1 * inv;
    dalpha[r2_index] -= r2 * inv;
    let height_sq = r1_sq * inv - alpha * alpha;
    let mut dheight_sq: [f64; P] =
        std::array::from_fn(|j| -(r1_sq * inv * inv) * dbase_sq[j] - 2.0 * alpha * dalpha[j]);
    dheight_sq[r1_index] += 2.0 * r1 * inv;
    let (gamma, dgamma_scale) = if height_sq > 0.0 {
        let gamma = side * height_sq.sqrt();
        (gamma, 0.5 / gamma)
    } else {
        (0.0, 0.0)
    };
    let mut grad = SMatrix::<f64, 2, P>::zeros();
    let mut dconstraint = Gradient::<P>::zeros();
    for j in 0..P {
        let dgamma = dgamma_scale * dheight_sq[j];
        grad[(0, j)] =
            p1.grad[(0, j)] + vx * dalpha[j] + alpha * dvx[j] - vy * dgamma - gamma * dvy[j];
        grad[(1, j)] =
            p1.grad[(1, j)] + vy * dalpha[j] + alpha * dvy[j] + vx * dgamma + gamma * dvx[j];
        dconstraint[j] = -(base_sq * dheight_sq[j] + height_sq * dbase_sq[j]);
    }
    let point = TangentPoint {
        value: p1.value + alpha * base + gamma * perp(base),
        grad,
    };
    (point, -height_sq * base_sq, dconstraint)
}
