//! Position solution of the six-bar linkage by three triangulations (eqs. 3–10), in the form that
//! natural coordinates intend: no transcendental function per pose, only square roots.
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
//! out of the same numbers. A triangle that cannot close (`g > 0`) takes `h = 0` (SPEC §2), so the
//! pose stays finite and the penalty of eq. 13 acts.
//!
//! The transmission angle at each of the four joints where a tie rod meets another link
//! ([`TRANSMISSION_JOINTS`]: C1, D1, D2, C2; SPEC §7) is the angle between the two links' lines,
//! folded into [0, 90] degrees: `mu = acos(|u.v| / (|u| |v|))`.

// Lane loops index several arrays in lockstep; iterators over one of them would hide that.
#![allow(clippy::needless_range_loop)]

use nalgebra::Vector2;

use super::Configuration;
use super::design::{BETA, Design};
use super::vehicle::Vehicle;

/// Smallest squared base length a triangulation divides by; a coincident base (`P1 = P2`) is
/// treated as a base of this length so that nothing is infinite or NaN.
pub(crate) const MIN_BASE_SQ: f64 = 1e-18;

/// `R` of eqs. 5–8: rotation by +90 degrees.
#[inline(always)]
pub(crate) fn perp(v: Vector2<f64>) -> Vector2<f64> {
    Vector2::new(-v.y, v.x)
}

/// The triangulation of eqs. 5–8 (in the form of the module docs) for `L` triangles with the
/// same radii at once, without branches: the points `X` and their constraints `g = l^2 - r1^2`
/// (eq. 15).
#[inline(always)]
fn triangulate_lanes<const L: usize>(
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
        // h = 0 where the triangle cannot close (SPEC §2); max() also maps a NaN to 0.
        let gamma = side * height_sq.max(0.0).sqrt();
        x[l] = p1x[l] + alpha * vx - gamma * vy;
        y[l] = p1y[l] + alpha * vy + gamma * vx;
        g[l] = -height_sq * base_sq;
    }
    (x, y, g)
}

/// A point of the linkage (SPEC §1), to name the ends of the links that meet at a joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Node {
    /// The left kingpin `A1 = (0, 0)`.
    LeftKingpin,
    /// `C1`, the left steering arm's end (eq. 3).
    C1,
    /// `D1`, the left tie rod's bellcrank end (eq. 6).
    D1,
    /// `D2`, the right tie rod's bellcrank end (eq. 7).
    D2,
    /// `C2`, the right steering arm's end (eq. 8).
    C2,
    /// The bellcrank pivot `B`.
    Pivot,
    /// The right kingpin `A2`.
    RightKingpin,
}

/// The link a tie rod meets at a transmission joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DrivenLink {
    /// A steering arm (length `a`).
    SteeringArm,
    /// A bellcrank arm (length `c`).
    BellcrankArm,
}

/// A joint where a tie rod meets another link: its transmission angle is the angle between the
/// lines `at -> tie_rod_end` and `at -> link_end`, folded into [0, 90] degrees (SPEC §7).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TransmissionJoint {
    /// The joint's name (`C1`, `D1`, `D2`, `C2`).
    pub name: &'static str,
    /// The joint.
    pub at: Node,
    /// The other end of the tie rod.
    pub tie_rod_end: Node,
    /// The other end of the link the tie rod meets.
    pub link_end: Node,
    /// Which link that is.
    pub link: DrivenLink,
}

/// The four transmission joints of SPEC §7, in the order every array of transmission angles uses:
/// C1 (tie rod `C1D1` against steering arm `A1C1`), D1 (`C1D1` against bellcrank arm `BD1`),
/// D2 (`D2C2` against bellcrank arm `BD2`), C2 (`D2C2` against steering arm `A2C2`).
pub const TRANSMISSION_JOINTS: [TransmissionJoint; 4] = [
    TransmissionJoint {
        name: "C1",
        at: Node::C1,
        tie_rod_end: Node::D1,
        link_end: Node::LeftKingpin,
        link: DrivenLink::SteeringArm,
    },
    TransmissionJoint {
        name: "D1",
        at: Node::D1,
        tie_rod_end: Node::C1,
        link_end: Node::Pivot,
        link: DrivenLink::BellcrankArm,
    },
    TransmissionJoint {
        name: "D2",
        at: Node::D2,
        tie_rod_end: Node::C2,
        link_end: Node::Pivot,
        link: DrivenLink::BellcrankArm,
    },
    TransmissionJoint {
        name: "C2",
        at: Node::C2,
        tie_rod_end: Node::D2,
        link_end: Node::RightKingpin,
        link: DrivenLink::SteeringArm,
    },
];

/// `L` poses side by side (the fields of [`Pose`], one array per coordinate).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Poses<const L: usize> {
    /// `C1` (eq. 3).
    pub c1x: [f64; L],
    /// `C1` (eq. 3).
    pub c1y: [f64; L],
    /// `D1` (eq. 6).
    pub d1x: [f64; L],
    /// `D1` (eq. 6).
    pub d1y: [f64; L],
    /// `D2` (eq. 7).
    pub d2x: [f64; L],
    /// `D2` (eq. 7).
    pub d2y: [f64; L],
    /// `C2` (eq. 8).
    pub c2x: [f64; L],
    /// `C2` (eq. 8).
    pub c2y: [f64; L],
    /// `l1^2 - b^2` (eq. 15).
    pub g1: [f64; L],
    /// `l2^2 - d^2` (eq. 15).
    pub g2: [f64; L],
    /// `l3^2 - b^2` (eq. 15).
    pub g3: [f64; L],
}

impl<const L: usize> Poses<L> {
    /// The coordinates of a node in every lane.
    #[inline(always)]
    fn node(&self, linkage: &Linkage, node: Node) -> ([f64; L], [f64; L]) {
        match node {
            Node::LeftKingpin => ([0.0; L], [0.0; L]),
            Node::C1 => (self.c1x, self.c1y),
            Node::D1 => (self.d1x, self.d1y),
            Node::D2 => (self.d2x, self.d2y),
            Node::C2 => (self.c2x, self.c2y),
            Node::Pivot => ([linkage.pivot.x; L], [linkage.pivot.y; L]),
            Node::RightKingpin => ([linkage.right_kingpin.x; L], [linkage.right_kingpin.y; L]),
        }
    }
}

/// The linkage a design and a configuration make on a vehicle, with everything that does not
/// depend on the steering angle computed once (the sine and cosine of `beta` among them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linkage {
    /// Steering arm length `a`.
    pub arm: f64,
    /// Tie rod length `b`.
    pub tie_rod: f64,
    /// Bellcrank arm length `c`.
    pub crank_arm: f64,
    /// Bellcrank base length `d`.
    pub crank_base: f64,
    /// Bellcrank pivot `B`.
    pub pivot: Vector2<f64>,
    /// Right kingpin `A2`.
    pub right_kingpin: Vector2<f64>,
    /// `cos(beta)`.
    pub cos_beta: f64,
    /// `sin(beta)`.
    pub sin_beta: f64,
    /// The configuration signs `(t1, t2, t3)` (eq. 11).
    pub sides: [f64; 3],
}

/// The linkage's pose at one input angle: the natural coordinates of eq. 9 plus `C1`, and the
/// three assembly constraints of eq. 15.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Left tie-rod end on the steering arm, `C1` (eq. 3).
    pub c1: Vector2<f64>,
    /// Left tie-rod end on the bellcrank, `D1` (eq. 6).
    pub d1: Vector2<f64>,
    /// Right tie-rod end on the bellcrank, `D2` (eq. 7).
    pub d2: Vector2<f64>,
    /// Right tie-rod end on the steering arm, `C2` (eq. 8).
    pub c2: Vector2<f64>,
    /// `g = [l1^2 - b^2, l2^2 - d^2, l3^2 - b^2]` (eq. 15).
    pub constraints: [f64; 3],
}

impl Pose {
    /// The position of a node in this pose.
    pub fn node(&self, linkage: &Linkage, node: Node) -> Vector2<f64> {
        match node {
            Node::LeftKingpin => Vector2::zeros(),
            Node::C1 => self.c1,
            Node::D1 => self.d1,
            Node::D2 => self.d2,
            Node::C2 => self.c2,
            Node::Pivot => linkage.pivot,
            Node::RightKingpin => linkage.right_kingpin,
        }
    }

    /// The transmission angles at the joints of [`TRANSMISSION_JOINTS`] (degrees, in [0, 90]),
    /// from the actual directions of the links in this pose.
    pub fn transmission_angles_deg(&self, linkage: &Linkage) -> [f64; 4] {
        TRANSMISSION_JOINTS.map(|joint| {
            let at = self.node(linkage, joint.at);
            line_angle_deg(
                self.node(linkage, joint.tie_rod_end) - at,
                self.node(linkage, joint.link_end) - at,
            )
        })
    }

    /// True when all three triangles close (every `g <= 0`, eq. 15).
    pub fn closes(&self) -> bool {
        self.constraints.iter().all(|&g| g <= 0.0)
    }
}

impl Linkage {
    /// The linkage of design `x` in configuration `t` on `vehicle`.
    pub fn new(vehicle: &Vehicle, x: &Design, configuration: Configuration) -> Linkage {
        let (sin_beta, cos_beta) = x[BETA].to_radians().sin_cos();
        Linkage {
            arm: x[0],
            tie_rod: x[1],
            crank_arm: x[2],
            crank_base: x[3],
            pivot: vehicle.pivot_point(x[4]),
            right_kingpin: vehicle.right_kingpin(),
            cos_beta,
            sin_beta,
            sides: configuration.factors(),
        }
    }

    /// `C1` for an inner angle given by its sine and cosine (eqs. 3–4): the arm points at
    /// `phi = delta_i - beta + 180`, so `cos phi = -cos(delta_i - beta)` and
    /// `sin phi = -sin(delta_i - beta)`, expanded so that no angle is formed.
    #[inline(always)]
    pub fn left_arm_end(&self, sin_inner: f64, cos_inner: f64) -> Vector2<f64> {
        let cos_phi = -(cos_inner * self.cos_beta + sin_inner * self.sin_beta);
        let sin_phi = -(sin_inner * self.cos_beta - cos_inner * self.sin_beta);
        Vector2::new(self.arm * cos_phi, self.arm * sin_phi)
    }

    /// The pose at the left-wheel angle `delta_i` given by its sine and cosine (eqs. 3–8).
    #[inline(always)]
    pub fn pose(&self, sin_inner: f64, cos_inner: f64) -> Pose {
        let p = self.poses(&[sin_inner], &[cos_inner]);
        Pose {
            c1: Vector2::new(p.c1x[0], p.c1y[0]),
            d1: Vector2::new(p.d1x[0], p.d1y[0]),
            d2: Vector2::new(p.d2x[0], p.d2y[0]),
            c2: Vector2::new(p.c2x[0], p.c2y[0]),
            constraints: [p.g1[0], p.g2[0], p.g3[0]],
        }
    }

    /// The poses at `L` left-wheel angles at once (eqs. 3–8), lane by lane and without branches,
    /// so that the compiler can keep the lanes in SIMD registers. [`Linkage::pose`] is the one-lane
    /// case, so there is one implementation of the position solution.
    #[inline(always)]
    pub fn poses<const L: usize>(&self, sin_inner: &[f64; L], cos_inner: &[f64; L]) -> Poses<L> {
        let mut c1x = [0.0; L];
        let mut c1y = [0.0; L];
        for l in 0..L {
            let c1 = self.left_arm_end(sin_inner[l], cos_inner[l]);
            c1x[l] = c1.x;
            c1y[l] = c1.y;
        }
        let bx = [self.pivot.x; L];
        let by = [self.pivot.y; L];
        let ax = [self.right_kingpin.x; L];
        let ay = [self.right_kingpin.y; L];
        let (d1x, d1y, g1) = triangulate_lanes(
            &c1x,
            &c1y,
            &bx,
            &by,
            self.tie_rod,
            self.crank_arm,
            self.sides[0],
        );
        let (d2x, d2y, g2) = triangulate_lanes(
            &d1x,
            &d1y,
            &bx,
            &by,
            self.crank_base,
            self.crank_arm,
            self.sides[1],
        );
        let (c2x, c2y, g3) =
            triangulate_lanes(&d2x, &d2y, &ax, &ay, self.tie_rod, self.arm, self.sides[2]);
        Poses {
            c1x,
            c1y,
            d1x,
            d1y,
            d2x,
            d2y,
            c2x,
            c2y,
            g1,
            g2,
            g3,
        }
    }

    /// `|tie rod| |link|` at a transmission joint from the design lengths: `b a` at a steering arm,
    /// `b c` at a bellcrank arm.
    #[inline(always)]
    pub fn joint_lengths(&self, joint: &TransmissionJoint) -> f64 {
        self.tie_rod
            * match joint.link {
                DrivenLink::SteeringArm => self.arm,
                DrivenLink::BellcrankArm => self.crank_arm,
            }
    }

    /// `cos mu = u.v / (|u| |v|)` at each joint of [`TRANSMISSION_JOINTS`] in `L` poses, `u` along
    /// the tie rod and `v` along the link it meets, both from the joint (SPEC §7). The norms are
    /// the design lengths of [`Linkage::joint_lengths`], equal to the actual ones wherever the
    /// triangles close, so no square root is taken; `|cos mu| <= cos(mu_min)` exactly when the
    /// folded angle is at least `mu_min`. The objective's value and its Jacobian both read the
    /// cosine from here.
    #[inline(always)]
    pub fn transmission_cosines<const L: usize>(&self, poses: &Poses<L>) -> [[f64; L]; 4] {
        TRANSMISSION_JOINTS.map(|joint| {
            let (jx, jy) = poses.node(self, joint.at);
            let (ux, uy) = poses.node(self, joint.tie_rod_end);
            let (vx, vy) = poses.node(self, joint.link_end);
            let inv_lengths = 1.0 / self.joint_lengths(&joint).max(f64::MIN_POSITIVE);
            std::array::from_fn(|l| {
                ((ux[l] - jx[l]) * (vx[l] - jx[l]) + (uy[l] - jy[l]) * (vy[l] - jy[l]))
                    * inv_lengths
            })
        })
    }

    /// `(sin delta_o, cos delta_o)` of the right wheel (eq. 10) read off the unit vector along
    /// `C2 - A2`, which points at `delta_o + beta`; no angle is formed. A degenerate arm (`C2 = A2`)
    /// reads as the angle 0 of that vector, as `atan2(0, 0)` does.
    #[inline(always)]
    pub fn outer_sin_cos(&self, pose: &Pose) -> (f64, f64) {
        let (s, c) = self.outer_sin_cos_lanes(&[pose.c2.x], &[pose.c2.y]);
        (s[0], c[0])
    }

    /// [`Linkage::outer_sin_cos`] for `L` poses at once, given their `C2`.
    #[inline(always)]
    pub fn outer_sin_cos_lanes<const L: usize>(
        &self,
        c2x: &[f64; L],
        c2y: &[f64; L],
    ) -> ([f64; L], [f64; L]) {
        let mut sin_outer = [0.0; L];
        let mut cos_outer = [0.0; L];
        for l in 0..L {
            let ux = c2x[l] - self.right_kingpin.x;
            let uy = c2y[l] - self.right_kingpin.y;
            let length_sq = ux * ux + uy * uy;
            let inv = 1.0 / length_sq.sqrt();
            let degenerate = length_sq <= 0.0 || length_sq.is_nan();
            let cos_theta = if degenerate { 1.0 } else { ux * inv };
            let sin_theta = if degenerate { 0.0 } else { uy * inv };
            sin_outer[l] = sin_theta * self.cos_beta - cos_theta * self.sin_beta;
            cos_outer[l] = cos_theta * self.cos_beta + sin_theta * self.sin_beta;
        }
        (sin_outer, cos_outer)
    }

    /// `delta_o` in degrees, wrapped into (-180, 180] (eq. 10 written with `atan2`).
    pub fn outer_deg(&self, pose: &Pose) -> f64 {
        let (s, c) = self.outer_sin_cos(pose);
        wrap_deg(s.atan2(c).to_degrees())
    }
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
