//! The Ackermann trapezoid (docs/model.md): one tie rod `C1C2` joins the two steering arms.
//!
//! ```text
//! C2 = tri(C1, A2, b, a_R, t1)
//! ```
//!
//! with one assembly row, `l^2 - b^2` of that triangle (as eq. 15), and transmission angles at
//! `C1` and `C2`, the tie rod against each steering arm.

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
    Gradient, PARAMS, Seeds, TangentPoint, TangentPose, triangulate_tangent,
};
use super::super::vehicle::Vehicle;

/// The Ackermann trapezoid.
#[derive(Debug, Clone, Copy, Default)]
pub struct FourBar;

/// The declaration (see [`MechanismSpec`]).
const SPEC: MechanismSpec = MechanismSpec {
    name: "four_bar",
    description: "the Ackermann trapezoid (one tie rod joins the arms): x = [a, b, beta], sign t1",
    variables: &VARIABLES,
    lower: &LOWER,
    upper: &UPPER,
    signs: 1,
    // l^2 - b^2 of the tie rod's triangle.
    row_scales: &[1],
    joints: &JOINTS,
    drawing: DRAWING,
    uses_pivot: false,
    built_dimensions: &BUILT,
    // The one tie rod `C1C2`, re-set from `C1`.
    adjustable_tie_rod: AdjustableTieRod {
        length: Length::TieLeft,
        fixed_end: Node::C1,
        replaces: Some(1),
    },
};

impl MechanismModel for FourBar {
    fn spec(&self) -> &'static MechanismSpec {
        &SPEC
    }

    fn built_values(&self, l: &Linkage) -> Vec<f64> {
        vec![l.arm_left, l.arm_right, l.tie_left]
    }

    fn build(&self, l: &mut Linkage, p: &[f64]) {
        [l.arm_left, l.arm_right, l.tie_left] = [p[0], p[1], p[2]];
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

    fn reference_chain(
        &self,
        vehicle: &Vehicle,
        x: &Design,
        t: [f64; MAX_SIGNS],
        c1: Vector2<f64>,
    ) -> (Vector2<f64>, [f64; MAX_ROWS]) {
        let (a, b) = (x[0], x[1]);
        let (c2, g1) = triangulate(c1, vehicle.right_kingpin(), b, a, t[0]);
        (c2, [g1, 0.0, 0.0])
    }

    fn interval_chain(&self) -> Option<&dyn IntervalChain> {
        Some(self)
    }
}

impl IntervalChain for FourBar {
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
    let (c2, g1, arm) = last_triangle(c1, l.right_kingpin, l.tie_left, l.arm_right, t[0]);
    IntervalPose {
        c1,
        m1: zero,
        m2: zero,
        c2,
        g: [g1, zero.0, zero.0],
        arm,
    }
}

/// `x = [a, b, beta]`.
pub const VARIABLES: [usize; 3] = [0, 1, 5];

/// Default lower bounds (docs/model.md), in the order of `x`.
pub const LOWER: [f64; 3] = [8.0, 40.0, 225.0];

/// Default upper bounds (docs/model.md).
pub const UPPER: [f64; 3] = [20.0, 110.0, 315.0];

/// The built dimensions (docs/model.md#built-dimensions).
pub const BUILT: [&str; 5] = ["a_L", "a_R", "b", "beta_L", "beta_R"];

/// The tie rod against the left arm at `C1` and against the right arm at `C2`.
pub const JOINTS: [TransmissionJoint; 2] = [
    TransmissionJoint {
        name: "C1",
        at: Node::C1,
        tie_rod_end: Node::C2,
        link_end: Node::LeftKingpin,
        tie_rod: Length::TieLeft,
        link: Length::ArmLeft,
    },
    TransmissionJoint {
        name: "C2",
        at: Node::C2,
        tie_rod_end: Node::C1,
        link_end: Node::RightKingpin,
        tie_rod: Length::TieLeft,
        link: Length::ArmRight,
    },
];

/// The drawing: one path `A1 C1 C2 A2`.
pub const DRAWING: Drawing = Drawing {
    fill: &[],
    path: &[Node::LeftKingpin, Node::C1, Node::C2, Node::RightKingpin],
    markers: &[Node::C1, Node::C2],
    fixed: &[("A1", Node::LeftKingpin), ("A2", Node::RightKingpin)],
};

/// The chain in `L` lanes (module docs).
#[inline(always)]
fn chain_lanes<const L: usize>(linkage: &Linkage, c1x: [f64; L], c1y: [f64; L]) -> Poses<L> {
    let ax = [linkage.right_kingpin.x; L];
    let ay = [linkage.right_kingpin.y; L];
    let (c2x, c2y, g1) = triangulate_lanes(
        &c1x,
        &c1y,
        &ax,
        &ay,
        linkage.tie_left,
        linkage.arm_right,
        linkage.sides[0],
    );
    Poses {
        c1x,
        c1y,
        m1x: [0.0; L],
        m1y: [0.0; L],
        m2x: [0.0; L],
        m2y: [0.0; L],
        c2x,
        c2y,
        g: [g1, [0.0; L], [0.0; L]],
    }
}

/// The chain with its derivatives (module docs).
#[inline(always)]
fn chain_tangent<const P: usize>(
    linkage: &Linkage,
    seeds: &Seeds<P>,
    c1: TangentPoint<P>,
) -> TangentPose<P> {
    let right_kingpin = TangentPoint::constant(linkage.right_kingpin);
    let (c2, g1, dg1) = triangulate_tangent(
        &c1,
        &right_kingpin,
        (linkage.tie_left, seeds.tie_left),
        (linkage.arm_right, seeds.arm_right),
        linkage.sides[0],
    );
    let unused = TangentPoint::constant(Vector2::zeros());
    let mut rows = [(0.0, Gradient::<P>::zeros()); MAX_ROWS];
    rows[0] = (g1, dg1);
    TangentPose {
        c1,
        m1: unused,
        m2: unused,
        c2,
        rows,
        pivot: unused,
        right_kingpin,
    }
}
