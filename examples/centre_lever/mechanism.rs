//! A centre-lever steering linkage, defined outside steerbench: both tie rods meet one lever
//! `BD` pivoted at the bellcrank pivot `B` of the six-bar (placed by `e` as the vehicle's `pivot`
//! says), so the two triangulations
//!
//! ```text
//! D  = tri(C1, B,  b_L, c, t1)      row g1 = l1^2 - b_L^2 (as eq. 15)
//! C2 = tri(D,  A2, b_R, a_R, t2)    row g2 = l2^2 - b_R^2
//! ```
//!
//! carry `C1` to `C2` (eqs. 5–8 of the paper, on other bases). `x = [a, b, c, e, beta]`, two
//! signs. Transmission angles at `C1` and `C2` (each tie rod against its arm) and at `D` (each tie
//! rod against the lever). The right tie rod `DC2` is the adjustable one.
//!
//! The file uses only steerbench's public library, as a user's own crate would.

use nalgebra::Vector2;
use steerbench::model::Linkage;
use steerbench::model::design::{Design, MAX_SIGNS};
use steerbench::model::kinematics::{
    LANES, Length, MAX_ROWS, Node, Poses, TransmissionJoint, triangulate_lanes,
};
use steerbench::model::mechanism::{AdjustableTieRod, Drawing, MechanismModel, MechanismSpec};
use steerbench::model::reference::triangulate;
use steerbench::model::tangent::{
    Gradient, PARAMS, Seeds, TangentPoint, TangentPose, triangulate_tangent,
};
use steerbench::model::vehicle::Vehicle;

/// The centre-lever linkage.
#[derive(Debug, Clone, Copy, Default)]
pub struct CentreLever;

/// `x = [a, b, c, e, beta]` as indices of the union vector `[a, b, c, d, e, beta, r, h]`.
const VARIABLES: [usize; 5] = [0, 1, 2, 4, 5];
/// Default bounds for the paper's vehicle (track 76 cm): arms, tie rods about half the track,
/// the lever, the pivot's offset and the arm angle.
const LOWER: [f64; 5] = [8.0, 20.0, 5.0, -13.0, 225.0];
const UPPER: [f64; 5] = [20.0, 50.0, 20.0, 13.0, 315.0];
/// The built dimensions, named from steerbench's vocabulary of built links
/// (`BUILT_DIMENSION_NAMES`): the one lever arm is `c_L`.
const BUILT: [&str; 9] = [
    "a_L", "a_R", "b_L", "b_R", "c_L", "B_x", "B_y", "beta_L", "beta_R",
];
const JOINTS: [TransmissionJoint; 4] = [
    TransmissionJoint {
        name: "C1",
        at: Node::C1,
        tie_rod_end: Node::D1,
        link_end: Node::LeftKingpin,
        tie_rod: Length::TieLeft,
        link: Length::ArmLeft,
    },
    TransmissionJoint {
        name: "D_L",
        at: Node::D1,
        tie_rod_end: Node::C1,
        link_end: Node::Pivot,
        tie_rod: Length::TieLeft,
        link: Length::CrankLeft,
    },
    TransmissionJoint {
        name: "D_R",
        at: Node::D2,
        tie_rod_end: Node::C2,
        link_end: Node::Pivot,
        tie_rod: Length::TieRight,
        link: Length::CrankLeft,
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
const DRAWING: Drawing = Drawing {
    fill: &[],
    path: &[
        Node::LeftKingpin,
        Node::C1,
        Node::D1,
        Node::Pivot,
        Node::D1,
        Node::C2,
        Node::RightKingpin,
    ],
    markers: &[Node::C1, Node::D1, Node::C2],
    fixed: &[
        ("A1", Node::LeftKingpin),
        ("A2", Node::RightKingpin),
        ("B", Node::Pivot),
    ],
};

/// The chain in `L` lanes (module docs); `D` is both middle nodes.
#[inline(always)]
fn chain<const L: usize>(linkage: &Linkage, c1x: [f64; L], c1y: [f64; L]) -> Poses<L> {
    let (bx, by) = ([linkage.pivot.x; L], [linkage.pivot.y; L]);
    let (ax, ay) = ([linkage.right_kingpin.x; L], [linkage.right_kingpin.y; L]);
    let t = linkage.sides;
    let (dx, dy, g1) = triangulate_lanes(
        &c1x,
        &c1y,
        &bx,
        &by,
        linkage.tie_left,
        linkage.crank_left,
        t[0],
    );
    let (c2x, c2y, g2) = triangulate_lanes(
        &dx,
        &dy,
        &ax,
        &ay,
        linkage.tie_right,
        linkage.arm_right,
        t[1],
    );
    Poses {
        c1x,
        c1y,
        m1x: dx,
        m1y: dy,
        m2x: dx,
        m2y: dy,
        c2x,
        c2y,
        g: [g1, g2, [0.0; L]],
    }
}

/// The declaration (see [`MechanismSpec`]).
const SPEC: MechanismSpec = MechanismSpec {
    name: "centre_lever",
    description: "a centre lever (examples/centre_lever): both tie rods on one lever pivoted at B: \
         x = [a, b, c, e, beta], signs t1,t2",
    variables: &VARIABLES,
    lower: &LOWER,
    upper: &UPPER,
    signs: 2,
    // l1^2 - b_L^2 and l2^2 - b_R^2: both tie rods.
    row_scales: &[1, 1],
    joints: &JOINTS,
    drawing: DRAWING,
    uses_pivot: true,
    built_dimensions: &BUILT,
    //
    adjustable_tie_rod: AdjustableTieRod {
        length: Length::TieRight,
        fixed_end: Node::D2,
        replaces: None,
    },
};

impl MechanismModel for CentreLever {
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
            l.pivot.x,
            l.pivot.y,
        ]
    }

    fn build(&self, l: &mut Linkage, p: &[f64]) {
        [l.arm_left, l.arm_right, l.tie_left, l.tie_right] = [p[0], p[1], p[2], p[3]];
        (l.crank_left, l.crank_right) = (p[4], p[4]);
        l.pivot = Vector2::new(p[5], p[6]);
    }

    fn chain_lanes(&self, linkage: &Linkage, c1x: [f64; LANES], c1y: [f64; LANES]) -> Poses<LANES> {
        chain(linkage, c1x, c1y)
    }

    fn chain_one(&self, linkage: &Linkage, c1x: [f64; 1], c1y: [f64; 1]) -> Poses<1> {
        chain(linkage, c1x, c1y)
    }

    fn chain_tangent(
        &self,
        linkage: &Linkage,
        seeds: &Seeds<PARAMS>,
        c1: TangentPoint<PARAMS>,
    ) -> TangentPose<PARAMS> {
        let pivot = TangentPoint {
            value: linkage.pivot,
            grad: seeds.pivot,
        };
        let right_kingpin = TangentPoint::constant(linkage.right_kingpin);
        let t = linkage.sides;
        let (d, g1, dg1) = triangulate_tangent(
            &c1,
            &pivot,
            (linkage.tie_left, seeds.tie_left),
            (linkage.crank_left, seeds.crank_left),
            t[0],
        );
        let (c2, g2, dg2) = triangulate_tangent(
            &d,
            &right_kingpin,
            (linkage.tie_right, seeds.tie_right),
            (linkage.arm_right, seeds.arm_right),
            t[1],
        );
        TangentPose {
            c1,
            m1: d,
            m2: d,
            c2,
            rows: [(g1, dg1), (g2, dg2), (0.0, Gradient::zeros())],
            pivot,
            right_kingpin,
        }
    }

    fn reference_chain(
        &self,
        vehicle: &Vehicle,
        x: &Design,
        t: [f64; MAX_SIGNS],
        c1: Vector2<f64>,
    ) -> (Vector2<f64>, [f64; MAX_ROWS]) {
        let (a, b, c, e) = (x[0], x[1], x[2], x[4]);
        let (d, g1) = triangulate(c1, vehicle.pivot_point(e), b, c, t[0]);
        let (c2, g2) = triangulate(d, vehicle.right_kingpin(), b, a, t[1]);
        (c2, [g1, g2, 0.0])
    }
}
