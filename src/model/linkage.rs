//! A built linkage at work: the nominal [`Linkage`] of a design, the left arm `C1 = A1 + a_L (cos
//! phi, sin phi)`, `phi = delta_i - beta_L + 180` (eqs. 3–4), the mechanism's chain from `C1` to
//! `C2` in one pose ([`Pose`]), in [`LANES`] poses side by side and with exact derivatives, the
//! output `delta_o = wrap(atan2(C2 - A2) - beta_R)` (eq. 10), and the transmission angles `mu =
//! acos(|u.v| / (|u| |v|))` at the mechanism's joints (docs/model.md#transmission-joints).
//!
//! The [`Linkage`] itself is declared beside the [`MechanismModel`](super::mechanism::MechanismModel)
//! whose chains read it ([`super::mechanism`]); the triangulation and the nodes are
//! [`super::kinematics`], the derivatives' arithmetic [`super::tangent`].

// Lane loops index several arrays in lockstep; iterators over one of them would hide that.
#![allow(clippy::needless_range_loop)]

use nalgebra::Vector2;

use super::configuration::Configuration;
use super::design::{BETA, Design};
use super::kinematics::{
    LANES, Length, MAX_JOINTS, MAX_ROWS, Node, Poses, TransmissionJoint, line_angle_deg, perp,
    wrap_deg,
};
use super::mechanism::Linkage;
use super::tangent::{PARAMS, Seeds, TangentPoint, TangentPose, unit_row};
use super::vehicle::Vehicle;

impl<const L: usize> Poses<L> {
    /// The coordinates of a node in every lane.
    #[inline(always)]
    pub fn node(&self, linkage: &Linkage, node: Node) -> ([f64; L], [f64; L]) {
        match node {
            Node::LeftKingpin => ([0.0; L], [0.0; L]),
            Node::C1 => (self.c1x, self.c1y),
            Node::D1 | Node::R1 => (self.m1x, self.m1y),
            Node::D2 | Node::R2 => (self.m2x, self.m2y),
            Node::AboveR1 => (self.m1x, self.m1y.map(|y| y + 1.0)),
            Node::AboveR2 => (self.m2x, self.m2y.map(|y| y + 1.0)),
            Node::C2 => (self.c2x, self.c2y),
            Node::Pivot => ([linkage.pivot.x; L], [linkage.pivot.y; L]),
            Node::RightKingpin => ([linkage.right_kingpin.x; L], [linkage.right_kingpin.y; L]),
        }
    }
}

/// A built linkage's pose at one input angle: `C1`, the middle nodes, `C2`, and the assembly rows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Left tie-rod end on the steering arm, `C1` (eq. 3).
    pub c1: Vector2<f64>,
    /// The first middle node: `D1` (eq. 6) or `R1`.
    pub m1: Vector2<f64>,
    /// The second middle node: `D2` (eq. 7) or `R2`.
    pub m2: Vector2<f64>,
    /// Right tie-rod end on the steering arm, `C2` (eq. 8).
    pub c2: Vector2<f64>,
    /// The assembly rows (for the six-bar `g = [l1^2 - b^2, l2^2 - d^2, l3^2 - b^2]`, eq. 15);
    /// unused rows 0.
    pub constraints: [f64; MAX_ROWS],
}

impl Pose {
    /// The position of a node in this pose.
    pub fn node(&self, linkage: &Linkage, node: Node) -> Vector2<f64> {
        match node {
            Node::LeftKingpin => Vector2::zeros(),
            Node::C1 => self.c1,
            Node::D1 | Node::R1 => self.m1,
            Node::D2 | Node::R2 => self.m2,
            Node::AboveR1 => self.m1 + Vector2::new(0.0, 1.0),
            Node::AboveR2 => self.m2 + Vector2::new(0.0, 1.0),
            Node::C2 => self.c2,
            Node::Pivot => linkage.pivot,
            Node::RightKingpin => linkage.right_kingpin,
        }
    }

    /// The transmission angles at the mechanism's joints (degrees, in [0, 90]), from the actual
    /// directions of the links in this pose; slots past the mechanism's joints read 90, so the
    /// least of the four is the mechanism's least.
    pub fn transmission_angles_deg(&self, linkage: &Linkage) -> [f64; MAX_JOINTS] {
        let joints = linkage.mechanism.joints();
        std::array::from_fn(|j| {
            joints.get(j).map_or(90.0, |joint| {
                let at = self.node(linkage, joint.at);
                line_angle_deg(
                    self.node(linkage, joint.tie_rod_end) - at,
                    self.node(linkage, joint.link_end) - at,
                )
            })
        })
    }

    /// True when every part closes (every assembly row `<= 0`, eq. 15).
    pub fn closes(&self) -> bool {
        self.constraints.iter().all(|&g| g <= 0.0)
    }
}

impl Linkage {
    /// The nominal linkage of design `x` in `configuration` on `vehicle`: every pair of links
    /// equal (docs/model.md#built-dimensions).
    pub fn new(vehicle: &Vehicle, x: &Design, configuration: Configuration) -> Linkage {
        let mechanism = configuration.mechanism();
        let (sin_beta, cos_beta) = x[BETA].to_radians().sin_cos();
        Linkage {
            mechanism,
            arm_left: x[0],
            arm_right: x[0],
            tie_left: x[1],
            tie_right: x[1],
            crank_left: x[2],
            crank_right: x[2],
            crank_base: x[3],
            pivot: if mechanism.uses_pivot() {
                vehicle.pivot_point(x[4])
            } else {
                Vector2::zeros()
            },
            rack_length: x[6],
            rack_height: x[7],
            right_kingpin: vehicle.right_kingpin(),
            cos_beta_left: cos_beta,
            sin_beta_left: sin_beta,
            cos_beta_right: cos_beta,
            sin_beta_right: sin_beta,
            sides: configuration.factors(),
        }
    }

    /// Sets the length of a link (the unit length stays 1).
    pub fn set_length(&mut self, length: Length, value: f64) {
        match length {
            Length::ArmLeft => self.arm_left = value,
            Length::ArmRight => self.arm_right = value,
            Length::TieLeft => self.tie_left = value,
            Length::TieRight => self.tie_right = value,
            Length::CrankLeft => self.crank_left = value,
            Length::CrankRight => self.crank_right = value,
            Length::Unit => {}
        }
    }

    /// The length of a link.
    #[inline(always)]
    pub fn length(&self, length: Length) -> f64 {
        match length {
            Length::ArmLeft => self.arm_left,
            Length::ArmRight => self.arm_right,
            Length::TieLeft => self.tie_left,
            Length::TieRight => self.tie_right,
            Length::CrankLeft => self.crank_left,
            Length::CrankRight => self.crank_right,
            Length::Unit => 1.0,
        }
    }

    /// `C1` for an inner angle given by its sine and cosine (eqs. 3–4): the arm points at
    /// `phi = delta_i - beta_L + 180`, so `cos phi = -cos(delta_i - beta_L)` and
    /// `sin phi = -sin(delta_i - beta_L)`, expanded so that no angle is formed.
    #[inline(always)]
    pub fn left_arm_end(&self, sin_inner: f64, cos_inner: f64) -> Vector2<f64> {
        self.arm_left * self.left_arm_direction(sin_inner, cos_inner)
    }

    /// The unit vector along the left arm, `(cos phi, sin phi)` (eq. 4).
    #[inline(always)]
    pub fn left_arm_direction(&self, sin_inner: f64, cos_inner: f64) -> Vector2<f64> {
        let cos_phi = -(cos_inner * self.cos_beta_left + sin_inner * self.sin_beta_left);
        let sin_phi = -(sin_inner * self.cos_beta_left - cos_inner * self.sin_beta_left);
        Vector2::new(cos_phi, sin_phi)
    }

    /// The pose at the left-wheel angle `delta_i` given by its sine and cosine (eqs. 3–8).
    #[inline(always)]
    pub fn pose(&self, sin_inner: f64, cos_inner: f64) -> Pose {
        let c1 = self.left_arm_end(sin_inner, cos_inner);
        let p = self.mechanism.model().chain_one(self, [c1.x], [c1.y]);
        Pose {
            c1: Vector2::new(p.c1x[0], p.c1y[0]),
            m1: Vector2::new(p.m1x[0], p.m1y[0]),
            m2: Vector2::new(p.m2x[0], p.m2y[0]),
            c2: Vector2::new(p.c2x[0], p.c2y[0]),
            constraints: p.g.map(|g| g[0]),
        }
    }

    /// The poses at [`LANES`] left-wheel angles at once (eqs. 3–8), lane by lane and without
    /// branches, so that the compiler can keep the lanes in SIMD registers: `C1` here, the rest by
    /// the mechanism's chain ([`Linkage::pose`] is the one-lane case of the same chain).
    #[inline(always)]
    pub fn poses(&self, sin_inner: &[f64; LANES], cos_inner: &[f64; LANES]) -> Poses<LANES> {
        let mut c1x = [0.0; LANES];
        let mut c1y = [0.0; LANES];
        for l in 0..LANES {
            let c1 = self.left_arm_end(sin_inner[l], cos_inner[l]);
            c1x[l] = c1.x;
            c1y[l] = c1.y;
        }
        self.mechanism.model().chain_lanes(self, c1x, c1y)
    }

    /// `|tie rod| |link|` at a transmission joint from the built lengths.
    #[inline(always)]
    pub fn joint_lengths(&self, joint: &TransmissionJoint) -> f64 {
        self.length(joint.tie_rod) * self.length(joint.link)
    }

    /// `cos mu = u.v / (|u| |v|)` at each of the mechanism's joints in `L` poses, `u` along the
    /// tie rod and `v` along the link it meets, both from the joint (docs/model.md#transmission-joints). The norms are the
    /// built lengths of [`Linkage::joint_lengths`], equal to the actual ones wherever the parts
    /// close, so no square root is taken; `|cos mu| <= cos(mu_min)` exactly when the folded angle
    /// is at least `mu_min`. The objective's value and its Jacobian both read the cosine from
    /// here. Slots past the mechanism's joints are 0.
    #[inline(always)]
    pub fn transmission_cosines<const L: usize>(&self, poses: &Poses<L>) -> [[f64; L]; MAX_JOINTS] {
        let joints = self.mechanism.joints();
        std::array::from_fn(|j| {
            let Some(joint) = joints.get(j) else {
                return [0.0; L];
            };
            let (jx, jy) = poses.node(self, joint.at);
            let (ux, uy) = poses.node(self, joint.tie_rod_end);
            let (vx, vy) = poses.node(self, joint.link_end);
            let inv_lengths = 1.0 / self.joint_lengths(joint).max(f64::MIN_POSITIVE);
            std::array::from_fn(|l| {
                ((ux[l] - jx[l]) * (vx[l] - jx[l]) + (uy[l] - jy[l]) * (vy[l] - jy[l]))
                    * inv_lengths
            })
        })
    }

    /// `(sin delta_o, cos delta_o)` of the right wheel (eq. 10) read off the unit vector along
    /// `C2 - A2`, which points at `delta_o + beta_R`; no angle is formed. A degenerate arm
    /// (`C2 = A2`) reads as the angle 0 of that vector, as `atan2(0, 0)` does.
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
            sin_outer[l] = sin_theta * self.cos_beta_right - cos_theta * self.sin_beta_right;
            cos_outer[l] = cos_theta * self.cos_beta_right + sin_theta * self.sin_beta_right;
        }
        (sin_outer, cos_outer)
    }

    /// `delta_o` in degrees, wrapped into (-180, 180] (eq. 10 written with `atan2`).
    pub fn outer_deg(&self, pose: &Pose) -> f64 {
        let (s, c) = self.outer_sin_cos(pose);
        wrap_deg(s.atan2(c).to_degrees())
    }
}

impl Linkage {
    /// The pose at the left-wheel angle given by its sine and cosine, with its derivatives with
    /// respect to the parameters of `seeds` (eqs. 3–8 differentiated).
    pub fn tangent_pose(
        &self,
        seeds: &Seeds<PARAMS>,
        sin_inner: f64,
        cos_inner: f64,
    ) -> TangentPose<PARAMS> {
        let c1 = self.left_arm_tangent(seeds, sin_inner, cos_inner);
        self.mechanism.model().chain_tangent(self, seeds, c1)
    }

    /// `C1` with its derivatives (eqs. 3–4 differentiated), where every chain with derivatives
    /// starts.
    #[inline(always)]
    pub fn left_arm_tangent(
        &self,
        seeds: &Seeds<PARAMS>,
        sin_inner: f64,
        cos_inner: f64,
    ) -> TangentPoint<PARAMS> {
        const P: usize = PARAMS;
        // eqs. 3-4: C1 = a_L (cos phi, sin phi), phi = delta_i - beta_L + 180.
        let direction = self.left_arm_direction(sin_inner, cos_inner);
        let a = self.arm_left;
        let dbeta_rad = unit_row::<P>(seeds.beta_left) * std::f64::consts::PI / 180.0;
        TangentPoint {
            value: a * direction,
            grad: direction * unit_row::<P>(seeds.arm_left) - a * perp(direction) * dbeta_rad,
        }
    }
}
