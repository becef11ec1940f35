//! What a steering mechanism is (docs/model.md, docs/extending.md): the [`MechanismModel`] trait,
//! which a mechanism implements in a file of its own (the built-in three under
//! [`super::mechanisms`], or a program outside the crate), and the [`Mechanism`] handle the rest
//! of steerbench is written against; and the [`Linkage`], the built linkage the trait's chains
//! read, declared here with them (its poses are solved in [`super::linkage`]).
//!
//! Every mechanism shares the frame of docs/model.md, the left arm `C1 = A1 + a (cos phi, sin phi)`,
//! `phi = delta_i - beta + 180` (eqs. 3–4), and the output `delta_o = wrap(atan2(C2 - A2) -
//! beta)` (eq. 10); so the residual (eq. 2), the objective and penalty (eqs. 12–15), the metrics
//! (eq. 31), both turns, the transmission floor, the minimax and the tolerance analysis are
//! written once, over a [`Linkage`]. A mechanism adds only what differs:
//!
//! - its declaration ([`MechanismSpec`]): its name and a one-line description (help texts, error messages and lists of names are
//!   built from the registry of [`super::mechanisms`]);
//! - its design variables (a subset of the union vector `[a, b, c, d, e, beta, r, h]`, in its own
//!   order) and their default bounds;
//! - its branch signs (eq. 11);
//! - the chain from `C1` to `C2` over the built lengths of a [`Linkage`], in closed form lane by
//!   lane and with exact first derivatives, and its assembly rows;
//! - its transmission joints, its drawing, the settings it reads (the bellcrank pivot);
//! - its built dimensions (docs/model.md#built-dimensions) and its adjustable tie rod (the toe
//!   re-set of docs/tolerance.md);
//! - an independent reference chain, written as plainly as the paper writes eqs. 5–8, that the
//!   fast chain is tested against.

// Lane loops index several arrays in lockstep; iterators over one of them would hide that.
#![allow(clippy::needless_range_loop)]

use std::cmp::Ordering;
use std::hash::{Hash, Hasher};

use nalgebra::Vector2;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::design::{BETA, Design, MAX_SIGNS, N_VARS, VARIABLE_NAMES};
use super::interval_pose::IntervalChain;
use super::kinematics::{LANES, Length, MAX_ROWS, Node, Poses, TransmissionJoint};
use super::tangent::{PARAMS, Seeds, TangentPoint, TangentPose};
use super::vehicle::Vehicle;

/// What a mechanism declares: its name and variables, its signs and rows, its joints and
/// drawing, the settings it reads and the tie rod it adjusts. A `const` in the mechanism's file;
/// [`MechanismModel::spec`] hands it over.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MechanismSpec {
    /// The manifest, CSV and CLI spelling (`six_bar`): lower case, digits and `_`.
    pub name: &'static str,
    /// One line for help texts: what the mechanism is and its variables.
    pub description: &'static str,
    /// Its design variables, as indices into the union design vector
    /// ([`super::design::VARIABLE_NAMES`]), in the order of its own `x`.
    pub variables: &'static [usize],
    /// The default lower bounds (the search box of docs/model.md) in the order of its `x`, for
    /// the paper's vehicle (they scale with the vehicle: [`Mechanism::default_bounds_for`]).
    pub lower: &'static [f64],
    /// The default upper bounds, likewise.
    pub upper: &'static [f64],
    /// Number of branch signs (eq. 11): `2^k` configurations; at most [`MAX_SIGNS`].
    pub signs: usize,
    /// The assembly rows of a pose (each `<= 0` where its part closes; at most [`MAX_ROWS`]), one
    /// entry per row: the design variable (an index into the union vector) whose square scales
    /// it. A row is a squared distance less a squared link length (eq. 15, `l^2 - b^2`), so the
    /// step's QP divides it by that link's square and every mechanism's rows are relative
    /// (`qp.rs`): the six-bar's `[b, d, b]`.
    pub row_scales: &'static [usize],
    /// The transmission joints (docs/model.md#transmission-joints), in the order of every array
    /// of transmission angles; at most [`super::kinematics::MAX_JOINTS`].
    pub joints: &'static [TransmissionJoint],
    /// How a pose is drawn (the paper's Fig. 5).
    pub drawing: Drawing,
    /// True when the mechanism has the bellcrank pivot `B` that the vehicle's `pivot` and
    /// `pivot_y` place with the design's `e` (docs/model.md): the linkage's `pivot` is set only
    /// then, and a manifest's pivot settings are refused for a run without such a mechanism.
    pub uses_pivot: bool,
    /// The names of the built dimensions (docs/model.md#built-dimensions), each link and angle on
    /// its own, from [`super::design::BUILT_DIMENSION_NAMES`]; the last two are the arm angles
    /// `beta_L`, `beta_R`.
    pub built_dimensions: &'static [&'static str],
    /// The tie rod a mechanic adjusts (its length re-set so that the wheels are parallel
    /// straight ahead: docs/model.md#alignment).
    pub adjustable_tie_rod: AdjustableTieRod,
}

/// Everything a steering mechanism is: its declaration ([`MechanismSpec`]) and its kinematics.
/// Implement it for a unit struct in a file of its own and register it
/// ([`super::mechanisms::register`]); the objective, metrics, sweeps, minimax, alignment, the
/// tolerance analysis, manifests, CSV, report and CLI then know it by its name.
///
/// The chain is given twice, for [`LANES`] poses at once (the objective's precision points) and
/// for one (the dense sweeps): write it once as a function generic over the lane count, over the
/// helpers [`super::kinematics::triangulate_lanes`] and [`super::tangent::triangulate_tangent`],
/// and forward both methods to it (the built-in files show how).
pub trait MechanismModel: Send + Sync + 'static {
    /// The declaration.
    fn spec(&self) -> &'static MechanismSpec;

    /// The values of the built dimensions before the two arm angles, read off a linkage.
    fn built_values(&self, linkage: &Linkage) -> Vec<f64>;

    /// Sets a linkage's fields from the built dimensions before the two arm angles (the inverse
    /// of [`built_values`](Self::built_values)).
    fn build(&self, linkage: &mut Linkage, values: &[f64]);

    /// The chain from `C1` to `C2` in [`LANES`] poses, without branches (eqs. 5–8 for the
    /// six-bar; docs/model.md for the others).
    fn chain_lanes(&self, linkage: &Linkage, c1x: [f64; LANES], c1y: [f64; LANES]) -> Poses<LANES>;

    /// The same chain for one pose.
    fn chain_one(&self, linkage: &Linkage, c1x: [f64; 1], c1y: [f64; 1]) -> Poses<1>;

    /// The chain from `C1` to `C2` with exact derivatives with respect to the parameters of
    /// `seeds` (the design and the solved rod, [`PARAMS`]).
    fn chain_tangent(
        &self,
        linkage: &Linkage,
        seeds: &Seeds<PARAMS>,
        c1: TangentPoint<PARAMS>,
    ) -> TangentPose<PARAMS>;

    /// The chain as the paper writes it (eqs. 5–8 with `s`, `l` and `h` of each triangle,
    /// [`super::reference::triangulate`]), from `C1` of the nominal design `x` in the
    /// configuration of signs `t` (unused ones 0): `C2` and the assembly rows (unused ones 0).
    fn reference_chain(
        &self,
        vehicle: &Vehicle,
        x: &Design,
        t: [f64; MAX_SIGNS],
        c1: Vector2<f64>,
    ) -> (Vector2<f64>, [f64; MAX_ROWS]);

    /// The two sums of eq. 12 over the precision points of `terms` on `linkage`: `(sum_k f_k^2,
    /// P)`. Provided, and best left so: its body, [`objective_sums`], is compiled for each
    /// mechanism with its [`chain_lanes`](Self::chain_lanes) inlined, so that the objective makes
    /// one dynamic call per evaluation, not one per [`LANES`] points.
    fn objective_sums(&self, linkage: &Linkage, terms: &ObjectiveTerms<'_>) -> (f64, f64) {
        objective_sums(self, linkage, terms)
    }

    /// The pose with derivatives ([`chain_tangent`](Self::chain_tangent) from `C1` of
    /// [`Linkage::left_arm_tangent`]) at each input angle of `points` (its sine and cosine), handed
    /// to `visit` with its index, in order. Provided, and best left so: the default body is
    /// compiled for each mechanism with its chain inlined, so that the objective's Jacobian makes
    /// one dynamic call into the mechanism per evaluation, not one per point.
    fn tangent_poses(
        &self,
        linkage: &Linkage,
        seeds: &Seeds<PARAMS>,
        points: &[(f64, f64)],
        visit: &mut dyn FnMut(usize, &TangentPose<PARAMS>),
    ) {
        for (k, &(sin_inner, cos_inner)) in points.iter().enumerate() {
            let c1 = linkage.left_arm_tangent(seeds, sin_inner, cos_inner);
            visit(k, &self.chain_tangent(linkage, seeds, c1));
        }
    }

    /// The chain over intervals ([`IntervalChain`]), for `steerbench certify`
    /// (docs/certify.md). By default `None`: the mechanism runs everywhere else, and `certify`
    /// says that it has no interval chain.
    fn interval_chain(&self) -> Option<&dyn IntervalChain> {
        None
    }
}

/// [`LANES`] precision points of the objective: their sines, cosines and weights (1, or 0 for
/// padding).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrecisionLanes {
    /// `sin delta_i,k`.
    pub sin: [f64; LANES],
    /// `cos delta_i,k`.
    pub cos: [f64; LANES],
    /// 1, or 0 for a padding lane.
    pub weight: [f64; LANES],
}

/// What the sums of eq. 12 read besides the linkage ([`MechanismModel::objective_sums`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectiveTerms<'a> {
    /// The precision points, [`LANES`] at a time, the last chunk padded with zero weights.
    pub lanes: &'a [PrecisionLanes],
    /// `w / l`.
    pub track_ratio: f64,
    /// `cos(mu_min)` of the transmission floor, if one is set.
    pub transmission_cos_limit: Option<f64>,
}

/// The body of [`MechanismModel::objective_sums`], generic over the mechanism so that each one
/// gets its own copy of the loop with its chain inlined: eq. 2 and the penalty of eqs. 13–15 (and
/// the transmission floor of docs/model.md#transmission-joints) [`LANES`] points at a time, the
/// sums accumulated in point order, so the value does not depend on how the compiler vectorizes.
#[inline(always)]
pub fn objective_sums<M: MechanismModel + ?Sized>(
    model: &M,
    linkage: &Linkage,
    terms: &ObjectiveTerms<'_>,
) -> (f64, f64) {
    let mut ackermann = 0.0;
    let mut penalty = 0.0;
    for chunk in terms.lanes {
        // eqs. 3-4, as Linkage::poses, then the mechanism's chain, called statically.
        let mut c1x = [0.0; LANES];
        let mut c1y = [0.0; LANES];
        for l in 0..LANES {
            let c1 = linkage.left_arm_end(chunk.sin[l], chunk.cos[l]);
            c1x[l] = c1.x;
            c1y[l] = c1.y;
        }
        let poses = model.chain_lanes(linkage, c1x, c1y);
        let (sin_outer, cos_outer) = linkage.outer_sin_cos_lanes(&poses.c2x, &poses.c2y);
        let mut f_sq = [0.0; LANES];
        let mut violation_sq = [0.0; LANES];
        for l in 0..LANES {
            // eq. 2: sin(delta_i - delta_o) - (w/l) sin(delta_i) sin(delta_o).
            let f = chunk.sin[l] * cos_outer[l]
                - chunk.cos[l] * sin_outer[l]
                - terms.track_ratio * chunk.sin[l] * sin_outer[l];
            f_sq[l] = chunk.weight[l] * f * f;
            // eqs. 13-14 (a mechanism's unused rows are 0).
            let [v1, v2, v3] = [poses.g[0][l], poses.g[1][l], poses.g[2][l]].map(|g| g.max(0.0));
            violation_sq[l] = chunk.weight[l] * (v1 * v1 + v2 * v2 + v3 * v3);
        }
        if let Some(limit) = terms.transmission_cos_limit {
            // The floor at the joints of docs/model.md#transmission-joints: q = max(0, |cos mu| -
            // cos mu_min); a mechanism's unused joint slots have cos mu = 0.
            let cosines = linkage.transmission_cosines(&poses);
            for l in 0..LANES {
                let mut sum = 0.0;
                for cos_mu in &cosines {
                    let q = (cos_mu[l].abs() - limit).max(0.0);
                    sum += q * q;
                }
                violation_sq[l] += chunk.weight[l] * sum;
            }
        }
        for l in 0..LANES {
            ackermann += f_sq[l];
            penalty += violation_sq[l];
        }
    }
    (ackermann, penalty)
}

/// The adjustable tie rod of a mechanism: which built length it is, and the node at its other
/// end from `C2`, whose position straight ahead sets the length that aligns the wheels
/// (docs/model.md#alignment).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AdjustableTieRod {
    /// The tie rod's length.
    pub length: Length,
    /// The end that stays put while the rod is re-set (upstream of the rod in the chain).
    pub fixed_end: Node,
    /// The design variable (index into the union vector) that the re-set length replaces, where
    /// the rod is that variable's only link (the four-bar's `b`): under alignment it is solved,
    /// not free. `None` where the variable keeps its meaning elsewhere (the six-bar's `b` is the
    /// left tie rod too).
    pub replaces: Option<usize>,
}

/// How a mechanism's pose is drawn: a filled polygon (a ternary link), one polyline through the
/// links, the moving joints marked, and the fixed points named.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drawing {
    /// The corners of a filled ternary link (empty for none).
    pub fill: &'static [Node],
    /// One polyline that runs along every link.
    pub path: &'static [Node],
    /// The moving joints, marked.
    pub markers: &'static [Node],
    /// The fixed points with their names.
    pub fixed: &'static [(&'static str, Node)],
}

/// A registered mechanism: cheap to copy, compared by its place in the registry (the built-in
/// six-bar, four-bar and rack and pinion first, in that order, then those registered at run
/// time), written by name.
#[derive(Clone, Copy)]
pub struct Mechanism {
    model: &'static dyn MechanismModel,
    index: usize,
}

impl Mechanism {
    /// A handle on a model at place `index` of the registry (the registry's own constructor).
    pub(crate) const fn at(model: &'static dyn MechanismModel, index: usize) -> Mechanism {
        Mechanism { model, index }
    }

    /// The model behind the handle.
    pub fn model(self) -> &'static dyn MechanismModel {
        self.model
    }

    /// The declaration.
    pub fn spec(self) -> &'static MechanismSpec {
        self.model.spec()
    }

    /// The manifest and CSV spelling.
    pub fn name(self) -> &'static str {
        self.spec().name
    }

    /// The mechanism's design variables, as indices into the union design vector, in the order of
    /// its own `x`.
    pub fn variables(self) -> &'static [usize] {
        self.spec().variables
    }

    /// The names of its design variables, in the order of its `x`.
    pub fn variable_names(self) -> Vec<&'static str> {
        self.variables()
            .iter()
            .map(|&i| VARIABLE_NAMES[i])
            .collect()
    }

    /// True when the union vector's entry `index` is one of the mechanism's variables.
    pub fn has_variable(self, index: usize) -> bool {
        self.variables().contains(&index)
    }

    /// The default bounds (docs/model.md) in the mechanism's `x` order: `(lower, upper)`.
    pub fn default_bounds_x(self) -> (&'static [f64], &'static [f64]) {
        (self.spec().lower, self.spec().upper)
    }

    /// The default bounds as union design vectors (unused entries 0), for the paper's vehicle.
    pub fn default_bounds(self) -> (Design, Design) {
        let (lower, upper) = self.default_bounds_x();
        (self.design_of(lower), self.design_of(upper))
    }

    /// The default bounds for `vehicle`: every length and position (all but `beta`) scaled by
    /// [`Vehicle::scale`], the arm angle as it is; the paper's vehicle has a scale of exactly 1,
    /// so its bounds are [`Mechanism::default_bounds`] bit for bit.
    pub fn default_bounds_for(self, vehicle: &Vehicle) -> (Design, Design) {
        let (mut lower, mut upper) = self.default_bounds();
        let scale = vehicle.scale();
        for &i in self.variables() {
            if i != BETA {
                lower[i] *= scale;
                upper[i] *= scale;
            }
        }
        (lower, upper)
    }

    /// The union design vector of values given in the mechanism's `x` order (unused entries 0).
    pub fn design_of(self, values: &[f64]) -> Design {
        debug_assert_eq!(values.len(), self.variables().len());
        let mut x = [0.0; N_VARS];
        for (&i, &v) in self.variables().iter().zip(values) {
            x[i] = v;
        }
        x
    }

    /// The mechanism's `x` of a union design vector.
    pub fn values_of(self, x: &Design) -> Vec<f64> {
        self.variables().iter().map(|&i| x[i]).collect()
    }

    /// Number of branch signs (eq. 11): `2^k` configurations.
    pub fn sign_count(self) -> usize {
        self.spec().signs
    }

    /// Assembly rows per pose.
    pub fn constraint_rows(self) -> usize {
        self.spec().row_scales.len()
    }

    /// Each assembly row's scale variable ([`MechanismSpec::row_scales`]).
    pub fn row_scales(self) -> &'static [usize] {
        self.spec().row_scales
    }

    /// The transmission joints, in the order of every array of transmission angles.
    pub fn joints(self) -> &'static [TransmissionJoint] {
        self.spec().joints
    }

    /// How a pose is drawn.
    pub fn drawing(self) -> &'static Drawing {
        &self.spec().drawing
    }

    /// True when the mechanism has the bellcrank pivot ([`MechanismSpec::uses_pivot`]).
    pub fn uses_pivot(self) -> bool {
        self.spec().uses_pivot
    }

    /// The tie rod re-set at alignment ([`MechanismSpec::adjustable_tie_rod`]).
    pub fn adjustable_tie_rod(self) -> AdjustableTieRod {
        self.spec().adjustable_tie_rod
    }

    /// The names of the built dimensions.
    pub fn built_dimensions(self) -> &'static [&'static str] {
        self.spec().built_dimensions
    }
}

impl PartialEq for Mechanism {
    fn eq(&self, other: &Mechanism) -> bool {
        self.index == other.index
    }
}

impl Eq for Mechanism {}

impl Hash for Mechanism {
    fn hash<H: Hasher>(&self, state: &mut H) {
        self.index.hash(state);
    }
}

impl PartialOrd for Mechanism {
    fn partial_cmp(&self, other: &Mechanism) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Mechanism {
    fn cmp(&self, other: &Mechanism) -> Ordering {
        self.index.cmp(&other.index)
    }
}

impl std::fmt::Debug for Mechanism {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Mechanism({})", self.name())
    }
}

impl std::fmt::Display for Mechanism {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Serialize for Mechanism {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for Mechanism {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Mechanism, D::Error> {
        let name = String::deserialize(deserializer)?;
        Mechanism::from_name(&name).ok_or_else(|| {
            serde::de::Error::custom(format!(
                "unknown mechanism {name:?} (known: {})",
                Mechanism::names().join(", ")
            ))
        })
    }
}

/// A built linkage of a mechanism on a vehicle, in one configuration, with everything that does
/// not depend on the steering angle computed once (the sines and cosines of the arm angles among
/// them). Each link has its own length (docs/model.md#built-dimensions); a mechanism reads only the fields it has, the
/// others stay 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linkage {
    /// The mechanism.
    pub mechanism: Mechanism,
    /// Left steering arm `a_L`.
    pub arm_left: f64,
    /// Right steering arm `a_R`.
    pub arm_right: f64,
    /// Left tie rod `b_L` (the four-bar's one tie rod).
    pub tie_left: f64,
    /// Right tie rod `b_R`.
    pub tie_right: f64,
    /// Left bellcrank arm `c_L`.
    pub crank_left: f64,
    /// Right bellcrank arm `c_R`.
    pub crank_right: f64,
    /// Bellcrank base `d`.
    pub crank_base: f64,
    /// Bellcrank pivot `B`.
    pub pivot: Vector2<f64>,
    /// Rack length `r = |R1R2|`.
    pub rack_length: f64,
    /// Rack height `h` (the rack slides along `y = h`).
    pub rack_height: f64,
    /// Right kingpin `A2`.
    pub right_kingpin: Vector2<f64>,
    /// `cos(beta_L)`.
    pub cos_beta_left: f64,
    /// `sin(beta_L)`.
    pub sin_beta_left: f64,
    /// `cos(beta_R)`.
    pub cos_beta_right: f64,
    /// `sin(beta_R)`.
    pub sin_beta_right: f64,
    /// The configuration signs (eq. 11; unused ones 0).
    pub sides: [f64; 3],
}
