//! Steering linkages in natural coordinates (paper §2–4, docs/model.md): the paper's six-bar
//! (central bellcrank), the four-bar Ackermann trapezoid and the rack and pinion, on one model.
//!
//! The model knows nothing of solvers or files: a [`Vehicle`], a [`Design`] (eq. 16, widened to
//! every mechanism's variables) and a [`Configuration`] (the [`Mechanism`] and its branch signs,
//! eq. 11) give a [`Linkage`], whose pose at any steering angle is solved in closed form by
//! triangulations (eqs. 3–10; the chain between the arms is the mechanism's, in
//! [`mechanisms`]); an [`Objective`] sums the Ackermann residual of eq. 2 and the assembly
//! penalty of eqs. 13–15 over the precision points (eq. 12), with exact derivatives
//! ([`tangent`]); [`metrics`] sweeps a design densely for the structural error of eq. 31.

pub mod alignment;
pub mod configuration;
pub mod design;
pub mod interval;
pub mod interval_chain;
pub mod interval_dual;
pub mod interval_pose;
pub mod kinematics;
pub mod linkage;
pub mod mechanism;
pub mod mechanisms;
pub mod metrics;
pub mod objective;
pub mod reference;
pub mod sweep_error;
pub mod tangent;
pub mod tolerance;
pub mod vehicle;

pub use alignment::Alignment;
pub use configuration::Configuration;
pub use design::{Design, N_VARS, VARIABLE_NAMES};
pub use linkage::Pose;
pub use mechanism::{Linkage, Mechanism};
pub use metrics::{Metrics, Status, Sweep, SweepPoint};
pub use objective::{Breakdown, Linearization, Objective, ObjectiveSettings, Turns};
pub use vehicle::{Pivot, Vehicle};
