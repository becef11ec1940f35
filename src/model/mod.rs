//! The six-bar (central bellcrank) steering linkage in natural coordinates (paper §2–4, SPEC §1–3).
//!
//! The model knows nothing of solvers or files: a [`Vehicle`], a [`Design`] (eq. 16) and a
//! [`Configuration`] (eq. 11) give a [`Linkage`], whose pose at any steering angle is solved in
//! closed form by three triangulations (eqs. 3–10); an [`Objective`] sums the Ackermann residual
//! of eq. 2 and the assembly penalty of eqs. 13–15 over the precision points (eq. 12), with exact
//! derivatives; [`metrics`] sweeps a design densely for the structural error of eq. 31.

pub mod design;
pub mod kinematics;
pub mod metrics;
pub mod objective;
pub mod reference;
pub mod sweep_error;
pub mod vehicle;

pub use design::{Configuration, Design, N_VARS, VARIABLE_NAMES};
pub use kinematics::{Linkage, Pose};
pub use metrics::{Metrics, Status, Sweep, SweepPoint};
pub use objective::{Breakdown, Linearization, Objective, ObjectiveSettings, Turns};
pub use vehicle::{Pivot, Vehicle};
