//! Alignment (docs/model.md#alignment): the linkage as it is assembled. At assembly a mechanic
//! sets the mechanism's adjustable tie rod ([`crate::model::mechanism::AdjustableTieRod`]) so that
//! the wheels stand parallel straight ahead, `delta_o = 0` at `delta_i = 0`. Straight ahead
//! `C2` must then be
//!
//! ```text
//! T = A2 + a_R (cos beta_R, sin beta_R)          (eq. 10 with delta_o = 0)
//! ```
//!
//! and the rod, whose fixed end `P` (upstream of it in the chain) does not move when it is
//! re-set, has the length `L = |T - P(0)|`: a closed form, exact to rounding, whose derivative
//! with respect to the design is
//!
//! ```text
//! dL = (T - P)^T (dT - dP) / L,   dT = (cos beta_R, sin beta_R) da_R + a_R (-sin beta_R, cos beta_R) dbeta_R
//! ```
//!
//! (implicit differentiation of `|C2(0) - A2|`-alignment reduces to this because `C2(0) = T`
//! exactly where the design aligns). The configuration's branch of the rod's triangle lands on
//! `T` or on its mirror image across the base `P -> A2`: only the first aligns. A design aligns
//! when its branch lands on `T` and, where the rod keeps a design variable of its own (the
//! six-bar's and the rack's right tie rod, whose design length is `b`), `L` lies within
//! [`ALIGNMENT_REACH`] of that length; otherwise its status is `unaligned`.

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use super::mechanism::Linkage;

/// How a design is assembled (manifest `[objective] alignment`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Alignment {
    /// As designed: every link at its design length (the paper's formulation).
    #[default]
    None,
    /// The adjustable tie rod re-set so that the wheels are parallel straight ahead.
    Toe,
}

impl Alignment {
    /// The manifest spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Alignment::None => "none",
            Alignment::Toe => "toe",
        }
    }

    /// The alignment of a manifest or CLI spelling.
    pub fn parse(text: &str) -> Option<Alignment> {
        match text {
            "none" => Some(Alignment::None),
            "toe" => Some(Alignment::Toe),
            _ => None,
        }
    }
}

/// The relative change of the adjustable rod's design length beyond which a design does not
/// align: a tie rod's adjuster takes up a few centimetres, not half its length.
pub const ALIGNMENT_REACH: f64 = 0.5;

/// The reach row `g_L = ((L - b) / b)^2 - ALIGNMENT_REACH^2` of a rod solved to `L` whose design
/// length is `b` (docs/model.md#alignment): `<= 0` where the re-set stays within the reach. It is
/// the rule of the status and a constraint of the objective (its penalty and the QP's rows), so
/// the solvers are told what the status judges; dimensionless, as the transmission terms.
#[inline]
pub fn reach_row(solved: f64, designed: f64) -> f64 {
    let relative = (solved - designed) / designed;
    relative * relative - ALIGNMENT_REACH * ALIGNMENT_REACH
}

/// `(g_L, dg_L / dL, dg_L / db)` of [`reach_row`].
#[inline]
pub fn reach_row_gradient(solved: f64, designed: f64) -> (f64, f64, f64) {
    let relative = (solved - designed) / designed;
    let dl = 2.0 * relative / designed;
    (reach_row(solved, designed), dl, -dl * solved / designed)
}

/// Straight-ahead `|delta_o|` (degrees) above which a re-set linkage counts as on the mirror
/// branch (the closed form leaves some 1e-13 degrees where it aligns).
pub const ALIGNED_DEG: f64 = 1e-9;

impl Linkage {
    /// Where `C2` stands straight ahead when the wheels are parallel: `T` of the module docs.
    pub fn aligned_arm_end(&self) -> Vector2<f64> {
        self.right_kingpin + self.arm_right * Vector2::new(self.cos_beta_right, self.sin_beta_right)
    }

    /// Re-sets the adjustable tie rod to `L = |T - P(0)|` (module docs) and returns `L`.
    pub fn align_toe(&mut self) -> f64 {
        let rod = self.mechanism.adjustable_tie_rod();
        let straight = self.pose(0.0, 1.0);
        let length = (self.aligned_arm_end() - straight.node(self, rod.fixed_end)).norm();
        self.set_length(rod.length, length);
        length
    }

    /// `delta_o` straight ahead (degrees): 0 where the linkage is aligned.
    pub fn straight_outer_deg(&self) -> f64 {
        self.outer_deg(&self.pose(0.0, 1.0))
    }
}
