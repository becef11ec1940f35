//! The end take-off rack and pinion (docs/model.md). The rack slides along `x` on the line `y = h`; its
//! ball joints are `R1` and `R2 = R1 + (r, 0)`:
//!
//! ```text
//! R1 = (C1x + t1 sqrt(b_L^2 - (h - C1y)^2), h)     row  g1 = (h - C1y)^2 - b_L^2
//! C2 = tri(R2, A2, b_R, a_R, t2)                   row  g2 = l^2 - b_R^2 (as eq. 15)
//! ```
//!
//! `R1` is the point of the rack's line at distance `b_L` from `C1`, on the side `t1` (`+1`:
//! outboard of `C1`, towards `+x`); where the line is out of reach (`g1 > 0`) the root is taken as 0
//! and the penalty acts. Its derivative: with `q = b_L^2 - (h - C1y)^2`,
//! `dq = 2 b_L db_L - 2 (h - C1y)(dh - dC1y)`, `dR1 = (dC1x + t1 dq / (2 sqrt q), dh)` (0 for the
//! root's part where `q <= 0`), `dR2 = dR1 + (dr, 0)`.
//!
//! Transmission joints: at `C1` and `C2` the tie rod against the steering arm; at `R1` and `R2`
//! the tie rod against the normal of the rack's axis (a tie rod along the rack transmits best, 90
//! degrees, as for a slider-crank's slider).

use nalgebra::Vector2;

use super::super::design::{Design, MAX_SIGNS};
use super::super::interval::Interval;
use super::super::interval_dual::{Dual, Scalar};
use super::super::interval_pose::{
    IntervalChain, IntervalLinkage, IntervalPose, Point, last_triangle,
};
use super::super::kinematics::{
    LANES, Length, MAX_ROWS, Node, Poses, TransmissionJoint, triangulate_lanes,
};
use super::super::mechanism::{AdjustableTieRod, Drawing, Linkage, MechanismModel, MechanismSpec};
use super::super::reference::triangulate;
use super::super::tangent::{
    Gradient, PARAMS, Seeds, TangentPoint, TangentPose, triangulate_tangent, unit_row,
};
use super::super::vehicle::Vehicle;

/// The end take-off rack and pinion.
#[derive(Debug, Clone, Copy, Default)]
pub struct RackPinion;

/// The declaration (see [`MechanismSpec`]).
const SPEC: MechanismSpec = MechanismSpec {
    name: "rack_pinion",
    description: "the end take-off rack and pinion: x = [a, b, r, h, beta], signs t1,t2",
    variables: &VARIABLES,
    lower: &LOWER,
    upper: &UPPER,
    signs: 2,
    // (h - C1y)^2 - b_L^2 and l^2 - b_R^2: both tie rods.
    row_scales: &[1, 1],
    joints: &JOINTS,
    drawing: DRAWING,
    uses_pivot: false,
    built_dimensions: &BUILT,
    // The right tie rod `R2C2`, re-set from `R2`.
    adjustable_tie_rod: AdjustableTieRod {
        length: Length::TieRight,
        fixed_end: Node::R2,
        replaces: None,
    },
};

impl MechanismModel for RackPinion {
    fn spec(&self) -> &'static MechanismSpec {
        &SPEC
    }

    fn built_values(&self, l: &Linkage) -> Vec<f64> {
        vec![
            l.arm_left,
            l.arm_right,
            l.tie_left,
            l.tie_right,
            l.rack_length,
            l.rack_height,
        ]
    }

    fn build(&self, l: &mut Linkage, p: &[f64]) {
        [l.arm_left, l.arm_right, l.tie_left, l.tie_right] = [p[0], p[1], p[2], p[3]];
        [l.rack_length, l.rack_height] = [p[4], p[5]];
    }

    #[inline(always)]
    fn chain_lanes(&self, linkage: &Linkage, c1x: [f64; LANES], c1y: [f64; LANES]) -> Poses<LANES> {
        chain_lanes(linkage, c1x, c1y)
    }

    fn chain_one(&self, linkage: &Linkage, c1x: [f64; 1], c1y: [f64; 1]) -> Poses<1> {
        chain_lanes(linkage, c1x, c1y)
    }

    #[inline(always)]
    fn chain_tangent(
        &self,
        linkage: &Linkage,
        seeds: &Seeds<PARAMS>,
        c1: TangentPoint<PARAMS>,
    ) -> TangentPose<PARAMS> {
        chain_tangent(linkage, seeds, c1)
    }

    /// `R1`: the point of the line `y = h` at distance `b` from `C1`, on side `t1`.
    fn reference_chain(
        &self,
        vehicle: &Vehicle,
        x: &Design,
        t: [f64; MAX_SIGNS],
        c1: Vector2<f64>,
    ) -> (Vector2<f64>, [f64; MAX_ROWS]) {
        let (a, b, r, h) = (x[0], x[1], x[6], x[7]);
        let g1 = (h - c1.y).powi(2) - b * b;
        let r1 = Vector2::new(c1.x + t[0] * (-g1).max(0.0).sqrt(), h);
        let r2 = r1 + Vector2::new(r, 0.0);
        let (c2, g2) = triangulate(r2, vehicle.right_kingpin(), b, a, t[1]);
        (c2, [g1, g2, 0.0])
    }

    fn interval_chain(&self) -> Option<&dyn IntervalChain> {
        Some(self)
    }
}

impl IntervalChain for RackPinion {
    fn pose_interval(
        &self,
        linkage: &IntervalLinkage<Interval>,
        c1: Point<Interval>,
        sides: [f64; 3],
    ) -> IntervalPose<Interval> {
        interval_pose(linkage, c1, sides)
    }

    fn pose_dual(
        &self,
        linkage: &IntervalLinkage<Dual>,
        c1: Point<Dual>,
        sides: [f64; 3],
    ) -> IntervalPose<Dual> {
        interval_pose(linkage, c1, sides)
    }
}

/// The chain over a [`Scalar`] (the module docs' equations; `super::super::interval_pose` has the
/// triangles): one body for intervals and duals.
fn interval_pose<T: Scalar>(l: &IntervalLinkage<T>, c1: Point<T>, t: [f64; 3]) -> IntervalPose<T> {
    let zero = (T::point(0.0), T::point(0.0));
    let h = l.rack_height;
    let rise = h - c1.1;
    let reach_sq = (l.tie_left.sqr() - rise.sqr()).meet((l.tie_left - rise) * (l.tie_left + rise));
    let r1 = (c1.0 + reach_sq.sqrt_pos().scale(t[0]), h);
    let r2 = (r1.0 + l.rack_length, h);
    let (c2, g2, arm) = last_triangle(r2, l.right_kingpin, l.tie_right, l.arm_right, t[1]);
    IntervalPose {
        c1,
        m1: r1,
        m2: r2,
        c2,
        g: [-reach_sq, g2, zero.0],
        arm,
    }
}

/// `x = [a, b, r, h, beta]`.
pub const VARIABLES: [usize; 5] = [0, 1, 6, 7, 5];

/// Default lower bounds (docs/model.md), in the order of `x`.
pub const LOWER: [f64; 5] = [8.0, 10.0, 10.0, -40.0, 225.0];

/// Default upper bounds (docs/model.md).
pub const UPPER: [f64; 5] = [20.0, 50.0, 70.0, 20.0, 315.0];

/// The built dimensions (docs/model.md#built-dimensions).
pub const BUILT: [&str; 8] = ["a_L", "a_R", "b_L", "b_R", "r", "h", "beta_L", "beta_R"];

/// C1, R1, R2, C2 (module docs).
pub const JOINTS: [TransmissionJoint; 4] = [
    TransmissionJoint {
        name: "C1",
        at: Node::C1,
        tie_rod_end: Node::R1,
        link_end: Node::LeftKingpin,
        tie_rod: Length::TieLeft,
        link: Length::ArmLeft,
    },
    TransmissionJoint {
        name: "R1",
        at: Node::R1,
        tie_rod_end: Node::C1,
        link_end: Node::AboveR1,
        tie_rod: Length::TieLeft,
        link: Length::Unit,
    },
    TransmissionJoint {
        name: "R2",
        at: Node::R2,
        tie_rod_end: Node::C2,
        link_end: Node::AboveR2,
        tie_rod: Length::TieRight,
        link: Length::Unit,
    },
    TransmissionJoint {
        name: "C2",
        at: Node::C2,
        tie_rod_end: Node::R2,
        link_end: Node::RightKingpin,
        tie_rod: Length::TieRight,
        link: Length::ArmRight,
    },
];

/// The drawing: one path `A1 C1 R1 R2 C2 A2` (the rack is `R1 R2`).
pub const DRAWING: Drawing = Drawing {
    fill: &[],
    path: &[
        Node::LeftKingpin,
        Node::C1,
        Node::R1,
        Node::R2,
        Node::C2,
        Node::RightKingpin,
    ],
    markers: &[Node::C1, Node::R1, Node::R2, Node::C2],
    fixed: &[("A1", Node::LeftKingpin), ("A2", Node::RightKingpin)],
};

/// The chain in `L` lanes (module docs).
#[inline(always)]
fn chain_lanes<const L: usize>(linkage: &Linkage, c1x: [f64; L], c1y: [f64; L]) -> Poses<L> {
    let h = linkage.rack_height;
    let b_sq = linkage.tie_left * linkage.tie_left;
    let mut r1x = [0.0; L];
    let mut g1 = [0.0; L];
    let mut r2x = [0.0; L];
    for l in 0..L {
        let rise = h - c1y[l];
        let reach_sq = b_sq - rise * rise;
        // The root is taken as 0 where the rack's line is out of reach (docs/model.md); max() also maps
        // a NaN to 0.
        r1x[l] = c1x[l] + linkage.sides[0] * reach_sq.max(0.0).sqrt();
        g1[l] = -reach_sq;
        r2x[l] = r1x[l] + linkage.rack_length;
    }
    let rack_y = [h; L];
    let ax = [linkage.right_kingpin.x; L];
    let ay = [linkage.right_kingpin.y; L];
    let (c2x, c2y, g2) = triangulate_lanes(
        &r2x,
        &rack_y,
        &ax,
        &ay,
        linkage.tie_right,
        linkage.arm_right,
        linkage.sides[1],
    );
    Poses {
        c1x,
        c1y,
        m1x: r1x,
        m1y: rack_y,
        m2x: r2x,
        m2y: rack_y,
        c2x,
        c2y,
        g: [g1, g2, [0.0; L]],
    }
}

/// The chain with its derivatives (module docs).
#[inline(always)]
fn chain_tangent<const P: usize>(
    linkage: &Linkage,
    seeds: &Seeds<P>,
    c1: TangentPoint<P>,
) -> TangentPose<P> {
    let h = linkage.rack_height;
    let b = linkage.tie_left;
    let dh = unit_row::<P>(seeds.rack_height);
    let rise = h - c1.value.y;
    let reach_sq = b * b - rise * rise;
    let dreach_sq = 2.0 * b * unit_row::<P>(seeds.tie_left) - 2.0 * rise * (dh - c1.grad.row(1));
    let (root, droot_scale) = if reach_sq > 0.0 {
        let root = reach_sq.sqrt();
        (root, 0.5 / root)
    } else {
        (0.0, 0.0)
    };
    let side = linkage.sides[0];
    let mut r1_grad = c1.grad;
    r1_grad.set_row(0, &(c1.grad.row(0) + side * droot_scale * dreach_sq));
    r1_grad.set_row(1, &dh);
    let r1 = TangentPoint {
        value: Vector2::new(c1.value.x + side * root, h),
        grad: r1_grad,
    };
    let mut r2_grad = r1.grad;
    r2_grad.set_row(0, &(r1.grad.row(0) + unit_row::<P>(seeds.rack_length)));
    let r2 = TangentPoint {
        value: Vector2::new(r1.value.x + linkage.rack_length, h),
        grad: r2_grad,
    };
    let right_kingpin = TangentPoint::constant(linkage.right_kingpin);
    let (c2, g2, dg2) = triangulate_tangent(
        &r2,
        &right_kingpin,
        (linkage.tie_right, seeds.tie_right),
        (linkage.arm_right, seeds.arm_right),
        linkage.sides[1],
    );
    let mut rows = [(0.0, Gradient::<P>::zeros()); MAX_ROWS];
    rows[0] = (-reach_sq, -dreach_sq);
    rows[1] = (g2, dg2);
    TangentPose {
        c1,
        m1: r1,
        m2: r2,
        c2,
        rows,
        pivot: TangentPoint::constant(Vector2::zeros()),
        right_kingpin,
    }
}
