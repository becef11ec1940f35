//! The central-bellcrank six-bar (paper §3, Fig. 2; docs/model.md): three triangulations from `C1`.
//!
//! ```text
//! D1 = tri(C1, B, b_L, c_L, t1)     (eqs. 5–6)
//! D2 = tri(D1, B, d, c_R, t2)       (eq. 7; the base |B - D1| is c_L)
//! C2 = tri(D2, A2, b_R, a_R, t3)    (eq. 8)
//! ```
//!
//! with `B = (w/2 + e, pivot_y)` or `(w/2, e)` (the vehicle's `pivot` reading), and the assembly
//! rows `g = [l1^2 - b_L^2, l2^2 - d^2, l3^2 - b_R^2]` (eq. 15).

use nalgebra::Vector2;

use super::super::design::{Design, MAX_SIGNS};
use super::super::interval::Interval;
use super::super::interval_dual::{Dual, Scalar};
use super::super::interval_pose::{
    IntervalChain, IntervalLinkage, IntervalPose, Point, last_triangle,
    triangulate as triangulate_interval,
};
use super::super::kinematics::{
    LANES, Length, MAX_ROWS, Node, Poses, TransmissionJoint, triangulate_lanes,
};
use super::super::mechanism::{AdjustableTieRod, Drawing, Linkage, MechanismModel, MechanismSpec};
use super::super::reference::triangulate;
use super::super::tangent::{PARAMS, Seeds, TangentPoint, TangentPose, triangulate_tangent};
use super::super::vehicle::Vehicle;

/// The paper's central-bellcrank six-bar.
#[derive(Debug, Clone, Copy, Default)]
pub struct SixBar;

/// The declaration (see [`MechanismSpec`]).
const SPEC: MechanismSpec = MechanismSpec {
    name: "six_bar",
    description: "the paper's central-bellcrank six-bar: x = [a, b, c, d, e, beta], signs t1,t2,t3",
    variables: &VARIABLES,
    lower: &LOWER,
    upper: &UPPER,
    signs: 3,
    // l1^2 - b_L^2, l2^2 - d^2, l3^2 - b_R^2 (eq. 15).
    row_scales: &[1, 3, 1],
    joints: &JOINTS,
    drawing: DRAWING,
    uses_pivot: true,
    built_dimensions: &BUILT,
    // The right tie rod `D2C2`, re-set from `D2`.
    adjustable_tie_rod: AdjustableTieRod {
        length: Length::TieRight,
        fixed_end: Node::D2,
        replaces: None,
    },
};

impl MechanismModel for SixBar {
    fn spec(&self) -> &'static MechanismSpec {
        &SPEC
    }

    fn built_values(&self, l: &Linkage) -> Vec<f64> {
        vec![
            l.arm_left,
            l.arm_right,
            l.tie_left,
            l.tie_right,
            l.crank_left,
            l.crank_right,
            l.crank_base,
            l.pivot.x,
            l.pivot.y,
        ]
    }

    fn build(&self, l: &mut Linkage, p: &[f64]) {
        [l.arm_left, l.arm_right, l.tie_left, l.tie_right] = [p[0], p[1], p[2], p[3]];
        [l.crank_left, l.crank_right, l.crank_base] = [p[4], p[5], p[6]];
        l.pivot = Vector2::new(p[7], p[8]);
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
        let [_, b, c, d, e, ..] = *x;
        let a = x[0];
        let pivot = vehicle.pivot_point(e);
        let (d1, g1) = triangulate(c1, pivot, b, c, t[0]); // eqs. 5-6
        let (d2, g2) = triangulate(d1, pivot, d, c, t[1]); // eq. 7
        let (c2, g3) = triangulate(d2, vehicle.right_kingpin(), b, a, t[2]); // eq. 8
        (c2, [g1, g2, g3])
    }

    fn interval_chain(&self) -> Option<&dyn IntervalChain> {
        Some(self)
    }
}

impl IntervalChain for SixBar {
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
    let (d1, g1) = triangulate_interval(c1, l.pivot, l.tie_left, l.crank, t[0]);
    let (d2, g2) = triangulate_interval(d1, l.pivot, l.crank_base, l.crank, t[1]);
    let (c2, g3, arm) = last_triangle(d2, l.right_kingpin, l.tie_right, l.arm_right, t[2]);
    IntervalPose {
        c1,
        m1: d1,
        m2: d2,
        c2,
        g: [g1, g2, g3],
        arm,
    }
}

/// `x = [a, b, c, d, e, beta]` (eq. 16): the first six entries of the union vector.
pub const VARIABLES: [usize; 6] = [0, 1, 2, 3, 4, 5];

/// Default lower bounds (docs/model.md), in the order of `x`.
pub const LOWER: [f64; 6] = [8.0, 20.0, 5.0, 5.0, -13.0, 225.0];

/// Default upper bounds (docs/model.md).
pub const UPPER: [f64; 6] = [20.0, 50.0, 20.0, 20.0, 13.0, 315.0];

/// The built dimensions (docs/model.md#built-dimensions).
pub const BUILT: [&str; 11] = [
    "a_L", "a_R", "b_L", "b_R", "c_L", "c_R", "d", "B_x", "B_y", "beta_L", "beta_R",
];

/// The four transmission joints of docs/model.md#transmission-joints: C1 (tie rod `C1D1` against steering arm `A1C1`), D1
/// (`C1D1` against bellcrank arm `BD1`), D2 (`D2C2` against `BD2`), C2 (`D2C2` against `A2C2`).
pub const JOINTS: [TransmissionJoint; 4] = [
    TransmissionJoint {
        name: "C1",
        at: Node::C1,
        tie_rod_end: Node::D1,
        link_end: Node::LeftKingpin,
        tie_rod: Length::TieLeft,
        link: Length::ArmLeft,
    },
    TransmissionJoint {
        name: "D1",
        at: Node::D1,
        tie_rod_end: Node::C1,
        link_end: Node::Pivot,
        tie_rod: Length::TieLeft,
        link: Length::CrankLeft,
    },
    TransmissionJoint {
        name: "D2",
        at: Node::D2,
        tie_rod_end: Node::C2,
        link_end: Node::Pivot,
        tie_rod: Length::TieRight,
        link: Length::CrankRight,
    },
    TransmissionJoint {
        name: "C2",
        at: Node::C2,
        tie_rod_end: Node::D2,
        link_end: Node::RightKingpin,
        tie_rod: Length::TieRight,
        link: Length::ArmRight,
    },
];

/// The drawing: the bellcrank triangle filled, one path `A1 C1 D1 B D2 C2 A2 D2 D1`.
pub const DRAWING: Drawing = Drawing {
    fill: &[Node::Pivot, Node::D1, Node::D2],
    path: &[
        Node::LeftKingpin,
        Node::C1,
        Node::D1,
        Node::Pivot,
        Node::D2,
        Node::C2,
        Node::RightKingpin,
        Node::D2,
        Node::D1,
    ],
    markers: &[Node::C1, Node::D1, Node::D2, Node::C2],
    fixed: &[
        ("A1", Node::LeftKingpin),
        ("A2", Node::RightKingpin),
        ("B", Node::Pivot),
    ],
};

/// The chain in `L` lanes (module docs).
#[inline(always)]
fn chain_lanes<const L: usize>(linkage: &Linkage, c1x: [f64; L], c1y: [f64; L]) -> Poses<L> {
    let bx = [linkage.pivot.x; L];
    let by = [linkage.pivot.y; L];
    let ax = [linkage.right_kingpin.x; L];
    let ay = [linkage.right_kingpin.y; L];
    let sides = linkage.sides;
    let (d1x, d1y, g1) = triangulate_lanes(
        &c1x,
        &c1y,
        &bx,
        &by,
        linkage.tie_left,
        linkage.crank_left,
        sides[0],
    );
    let (d2x, d2y, g2) = triangulate_lanes(
        &d1x,
        &d1y,
        &bx,
        &by,
        linkage.crank_base,
        linkage.crank_right,
        sides[1],
    );
    let (c2x, c2y, g3) = triangulate_lanes(
        &d2x,
        &d2y,
        &ax,
        &ay,
        linkage.tie_right,
        linkage.arm_right,
        sides[2],
    );
    Poses {
        c1x,
        c1y,
        m1x: d1x,
        m1y: d1y,
        m2x: d2x,
        m2y: d2y,
        c2x,
        c2y,
        g: [g1, g2, g3],
    }
}

/// The chain with its derivatives (module docs).
#[inline(always)]
fn chain_tangent<const P: usize>(
    linkage: &Linkage,
    seeds: &Seeds<P>,
    c1: TangentPoint<P>,
) -> TangentPose<P> {
    let pivot = TangentPoint {
        value: linkage.pivot,
        grad: seeds.pivot,
    };
    let right_kingpin = TangentPoint::constant(linkage.right_kingpin);
    let sides = linkage.sides;
    let (d1, g1, dg1) = triangulate_tangent(
        &c1,
        &pivot,
        (linkage.tie_left, seeds.tie_left),
        (linkage.crank_left, seeds.crank_left),
        sides[0],
    );
    let (d2, g2, dg2) = triangulate_tangent(
        &d1,
        &pivot,
        (linkage.crank_base, seeds.crank_base),
        (linkage.crank_right, seeds.crank_right),
        sides[1],
    );
    let (c2, g3, dg3) = triangulate_tangent(
        &d2,
        &right_kingpin,
        (linkage.tie_right, seeds.tie_right),
        (linkage.arm_right, seeds.arm_right),
        sides[2],
    );
    TangentPose {
        c1,
        m1: d1,
        m2: d2,
        c2,
        rows: [(g1, dg1), (g2, dg2), (g3, dg3)],
        pivot,
        right_kingpin,
    }
}
