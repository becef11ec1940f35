//! What a design is worth to a mechanism designer, on a dense sweep (docs/metrics.md): the structural error
//! of eq. 31 for left turns and for right turns (with lock detection), the transmission angles at
//! the four joints of docs/model.md#transmission-joints, the `delta` and `delta_A` curves of eqs. 28–29, and the design's
//! status.
//!
//! A right turn that locks ends at the pose where a triangle goes flat: there a tie rod lies along
//! the link it drives and that joint's transmission angle is 0 by construction. The lock pose
//! bounds the reachable range but is not a pose the linkage can be driven through, so
//! `min_transmission_right_deg` is taken over the reachable sweep, without it; the steering error
//! is still taken up to the lock (docs/metrics.md). The angle falls continuously to 0 as the lock nears, so
//! for a locking design this minimum is the angle about one sweep step before the lock (it shrinks
//! as `sweep_points` grows): `right_locks` and `right_reach_deg` are what tell such a design.

use serde::{Deserialize, Serialize};

use super::design::Design;
use super::kinematics::wrap_deg;
use super::linkage::Pose;
use super::mechanism::Linkage;
use super::objective::{Objective, Turns};

/// How far (degrees of the left wheel) the right-turn search drives the linkage before it gives up:
/// a steering wheel that turns the outer wheel past 90 degrees is not steering.
pub const RIGHT_TURN_LIMIT_DEG: f64 = 90.0;

/// Step of the right-turn march (degrees of the left wheel) before bisection refines a crossing.
const RIGHT_TURN_STEP_DEG: f64 = 0.25;

/// Bisection steps that refine a right-turn crossing or lock (to about 1e-16 degrees).
const BISECTION_STEPS: usize = 52;

/// How far (degrees) the least transmission angle on the dense sweep may fall below the manifest's
/// floor before a design is [`Status::BelowFloor`]. The objective holds the floor at the precision
/// points only (docs/solvers.md), so a least-squares optimum may dip between them: 0.033 degrees at most
/// in the committed `transmission` runs within 0.1 % of the best F. The minimax refinement holds
/// it at every sweep point.
pub const FLOOR_TOLERANCE_DEG: f64 = 0.1;

/// The status of a design (docs/metrics.md), in order of precedence. The default claims nothing
/// (`unassembled`), for records built before their metrics.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize, Default,
)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Assembles over the whole left-turn sweep, the right wheel points forward, and (with a
    /// transmission floor) every transmission angle holds the floor on the dense sweep.
    Ok,
    /// Assembles and points forward, but some transmission angle on the dense sweep of a turning
    /// direction the objective includes (right turns: the reachable part) falls more than
    /// [`FLOOR_TOLERANCE_DEG`] below the manifest's `min_transmission_deg`: the design breaks a
    /// requirement the manifest states, so it is no success (issue 8).
    BelowFloor,
    /// Assembles, but the right wheel stands more than 90 degrees off in the straight-ahead pose: the
    /// sine form of eq. 2 cannot tell `delta_o` from `delta_o + 180`.
    Flipped,
    /// Some left-turn sweep point does not close.
    #[default]
    Unassembled,
    /// Under `alignment = "toe"`: the adjustable tie rod cannot set the wheels parallel straight
    /// ahead (its branch lands on the mirror image of the aligned arm end, or the length it needs
    /// is more than 50 % off its design length: docs/model.md#alignment).
    Unaligned,
}

impl Status {
    /// The CSV spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::BelowFloor => "below_floor",
            Status::Flipped => "flipped",
            Status::Unassembled => "unassembled",
            Status::Unaligned => "unaligned",
        }
    }
}

/// One point of a sweep, in terms of the inner and the outer wheel of that turn.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SweepPoint {
    /// Left-wheel angle `delta_i` (degrees; negative in a right turn).
    pub left_deg: f64,
    /// Right-wheel angle `delta_o` (degrees, wrapped into (-180, 180]).
    pub right_deg: f64,
    /// Inner-wheel angle of this turn: `delta_i` for a left turn, `-delta_o` for a right turn.
    pub inner_deg: f64,
    /// Outer-wheel angle of this turn: `delta_o` for a left turn, `-delta_i` for a right turn.
    pub outer_deg: f64,
    /// Ackermann outer angle for `inner_deg` (eq. 30).
    pub ackermann_outer_deg: f64,
    /// Structural error `eps = delta_oA - delta_o` (eq. 31), in this turn's wheels.
    pub error_deg: f64,
    /// Transmission angles at the mechanism's joints (the order of
    /// [`Mechanism::joints`](super::Mechanism::joints): the six-bar's C1, D1, D2, C2), each in
    /// [0, 90]; slots past its joints read 90.
    pub transmission_deg: [f64; 4],
    /// Whether all three triangles close here.
    pub closes: bool,
}

impl SweepPoint {
    /// `Delta delta = delta_i - delta_o` (eq. 28), in this turn's wheels.
    pub fn delta_deg(&self) -> f64 {
        self.inner_deg - self.outer_deg
    }

    /// `Delta delta_A = delta_i - delta_oA` (eq. 29), in this turn's wheels.
    pub fn delta_ackermann_deg(&self) -> f64 {
        self.inner_deg - self.ackermann_outer_deg
    }

    /// The least of the four transmission angles (docs/model.md#transmission-joints).
    pub fn min_transmission_deg(&self) -> f64 {
        self.transmission_deg.iter().copied().fold(90.0, f64::min)
    }
}

/// Both sweeps of a design.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// Left turns: `delta_i` evenly spaced on `[0, delta_i,max]`.
    pub left: Vec<SweepPoint>,
    /// Right turns: `delta_i` evenly spaced from 0 to where the right wheel reaches
    /// `-delta_i,max`, or to where the linkage locks.
    pub right: Vec<SweepPoint>,
    /// True when the right wheel never reaches `delta_i,max` inner: a triangle stops closing first,
    /// or the left wheel passes [`RIGHT_TURN_LIMIT_DEG`].
    pub right_locks: bool,
    /// True when the right turn ends where a triangle stops closing: the last point of `right` is
    /// that lock pose (a transmission angle of 0 there by construction).
    pub right_ends_at_lock: bool,
}

impl Sweep {
    /// The right-turn points the linkage can be driven through: all of `right` but a final lock
    /// pose.
    pub fn right_reachable(&self) -> &[SweepPoint] {
        let end = self.right.len() - usize::from(self.right_ends_at_lock && self.right.len() > 1);
        &self.right[..end]
    }
}

/// The metrics of docs/metrics.md for one design, in the column order of `steerbench evaluate`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// `F` at the precision points (eq. 12).
    pub objective: f64,
    /// `P` at the precision points (eq. 13, without `kappa`).
    pub penalty: f64,
    /// `max |eps|` over the sweeps of the turning directions the objective includes
    /// (docs/metrics.md#the-error-of-the-objectives-turns; degrees): the left turn's with
    /// `turns = "left"`, the worse of [`Metrics::max_err_left_deg`] and
    /// [`Metrics::max_err_right_deg`] with `turns = "both"`. What the report ranks by.
    pub max_err_deg: f64,
    /// RMS of `eps` over the left-turn sweep (degrees).
    pub rms_err_deg: f64,
    /// `delta_i` at which the left-turn maximum occurs (degrees).
    pub worst_inner_deg: f64,
    /// `max |eps|` over the left-turn sweep (degrees).
    pub max_err_left_deg: f64,
    /// `max |eps|` over the right-turn sweep (degrees), up to the lock if it locks.
    pub max_err_right_deg: f64,
    /// Smallest transmission angle of the four joints (docs/model.md#transmission-joints) over the left-turn sweep (degrees,
    /// in [0, 90]).
    pub min_transmission_deg: f64,
    /// Every triangle closes at every left-turn sweep point.
    pub assembles: bool,
    /// `ok`, `below_floor`, `flipped` or `unassembled`.
    pub status: Status,
    /// `sum f_k^2` at the precision points.
    pub ackermann: f64,
    /// RMS of `eps` over the right-turn sweep (degrees).
    pub rms_err_right_deg: f64,
    /// Right-wheel (inner) angle of the right-turn maximum (degrees).
    pub worst_right_inner_deg: f64,
    /// The right wheel's largest inner angle reached in a right turn (degrees).
    pub right_reach_deg: f64,
    /// The linkage cannot steer the right wheel to `delta_i,max` in a right turn.
    pub right_locks: bool,
    /// Smallest transmission angle of the four joints over the reachable right-turn sweep (degrees;
    /// a final lock pose excluded, see the module docs).
    pub min_transmission_right_deg: f64,
    /// `delta_o` in the straight-ahead pose (degrees).
    pub straight_outer_deg: f64,
}

/// Sweeps the design over both turning directions with `points` points each (at least 2).
pub fn sweep(objective: &Objective, x: &Design, points: usize) -> Sweep {
    let linkage = objective.linkage(x);
    sweep_linkage(objective, &linkage, points)
}

/// [`sweep`] of a built linkage (each link its own length, docs/model.md#built-dimensions) under the objective's vehicle.
pub fn sweep_linkage(objective: &Objective, linkage: &Linkage, points: usize) -> Sweep {
    let linkage = *linkage;
    let vehicle = objective.vehicle();
    let points = points.max(2);
    let max_inner = vehicle.max_inner_deg;
    let left = left_sweep_linkage(objective, &linkage, points);
    let march = RightTurn::march(&linkage, max_inner);
    let reach = march.reach_deg.clamp(0.0, max_inner);
    let mut from = 0;
    let right: Vec<SweepPoint> = (0..points)
        .map(|j| {
            let inner_deg = reach * j as f64 / (points - 1) as f64;
            let left_deg = march.left_for_inner(&linkage, inner_deg, &mut from);
            let (pose, right_deg) = pose_at(&linkage, left_deg);
            // Ackermann at the inner angle the right wheel actually has: where the target is not
            // reached (straight ahead the right wheel already stands past it) the pose is the
            // nearest one, and eq. 31 must compare it with its own Ackermann angle.
            let ackermann_outer_deg = ackermann_deg(objective, -right_deg);
            finish_point(
                &linkage,
                &pose,
                left_deg,
                right_deg,
                -right_deg,
                -left_deg,
                ackermann_outer_deg,
            )
        })
        .collect();
    // The last right point is the lock pose itself when the march ended at a lock and the right
    // wheel's inner angle is largest there (a wheel still turning when the linkage locks).
    let lock_left_deg = march.samples.last().map(|s| s.0);
    let right_ends_at_lock: bool = march.ends_at_lock
        && right
            .last()
            .is_some_and(|p: &SweepPoint| Some(p.left_deg) == lock_left_deg);
    Sweep {
        left,
        right,
        right_locks: march.locks,
        right_ends_at_lock,
    }
}

/// The left-turn sweep alone: `points` (at least 2) values of `delta_i` evenly spaced on
/// `[0, delta_i,max]` (the left half of [`sweep`]).
pub fn left_sweep(objective: &Objective, x: &Design, points: usize) -> Vec<SweepPoint> {
    let linkage = objective.linkage(x);
    left_sweep_linkage(objective, &linkage, points)
}

/// [`left_sweep`] of a built linkage.
pub fn left_sweep_linkage(
    objective: &Objective,
    linkage: &Linkage,
    points: usize,
) -> Vec<SweepPoint> {
    let linkage = *linkage;
    let points = points.max(2);
    let max_inner = objective.vehicle().max_inner_deg;
    (0..points)
        .map(|j| {
            let left_deg = max_inner * j as f64 / (points - 1) as f64;
            let (pose, right_deg) = pose_at(&linkage, left_deg);
            let inner_deg = left_deg;
            let ackermann_outer_deg = ackermann_deg(objective, inner_deg);
            finish_point(
                &linkage,
                &pose,
                left_deg,
                right_deg,
                inner_deg,
                right_deg,
                ackermann_outer_deg,
            )
        })
        .collect()
}

/// The metrics of a design (docs/metrics.md) on a sweep of `points` points per turning direction.
pub fn evaluate(objective: &Objective, x: &Design, points: usize) -> Metrics {
    let breakdown = objective.breakdown(x);
    let sweep = sweep(objective, x, points);
    let left = ErrorSummary::of(&sweep.left);
    let right = ErrorSummary::of(&sweep.right);
    let assembles = sweep.left.iter().all(|p| p.closes);
    let straight_outer_deg = sweep.left[0].right_deg;
    let min_transmission_right_deg = min_transmission(sweep.right_reachable());
    let status = match sweep_status(objective, &sweep) {
        Status::Unassembled => Status::Unassembled,
        _ if !objective.aligns(x) => Status::Unaligned,
        status => status,
    };
    let right_reach_deg = sweep
        .right
        .iter()
        .map(|p| p.inner_deg)
        .fold(0.0_f64, f64::max);
    Metrics {
        objective: breakdown.objective,
        ackermann: breakdown.ackermann,
        penalty: breakdown.penalty,
        max_err_deg: objective_turns_error(objective, left.max_abs, right.max_abs),
        max_err_left_deg: left.max_abs,
        rms_err_deg: left.rms,
        worst_inner_deg: left.worst_inner,
        max_err_right_deg: right.max_abs,
        rms_err_right_deg: right.rms,
        worst_right_inner_deg: right.worst_inner,
        right_reach_deg,
        right_locks: sweep.right_locks,
        min_transmission_deg: left.min_transmission,
        min_transmission_right_deg,
        straight_outer_deg,
        assembles,
        status,
    }
}

/// The status (docs/metrics.md) of a swept design, in order of precedence: `unassembled` (some
/// left-turn point does not close), `flipped` (the right wheel more than 90 degrees off straight
/// ahead), `below_floor`, else `ok`.
pub fn sweep_status(objective: &Objective, sweep: &Sweep) -> Status {
    let left_min = min_transmission(&sweep.left);
    let right_min = min_transmission(sweep.right_reachable());
    if !sweep.left.iter().all(|p| p.closes) {
        Status::Unassembled
    } else if sweep.left[0].right_deg.abs() > 90.0 {
        Status::Flipped
    } else if below_floor(objective, left_min, right_min) {
        Status::BelowFloor
    } else {
        Status::Ok
    }
}

/// The max structural error over the turning directions the objective includes, from each
/// direction's own (degrees): the left turn's, or with `turns = "both"` the worse of the two.
pub fn objective_turns_error(objective: &Objective, left_deg: f64, right_deg: f64) -> f64 {
    match objective.settings().turns {
        Turns::Left => left_deg,
        Turns::Both => left_deg.max(right_deg),
    }
}

/// Whether the least transmission angle over the sweeps the objective includes (docs/model.md#transmission-joints: the left
/// sweep, and the reachable right sweep with `turns = "both"`) falls more than
/// [`FLOOR_TOLERANCE_DEG`] below the manifest's floor; never without a floor.
fn below_floor(objective: &Objective, left_min_deg: f64, right_min_deg: f64) -> bool {
    let Some(floor) = objective.min_transmission_deg() else {
        return false;
    };
    let least = match objective.settings().turns {
        Turns::Left => left_min_deg,
        Turns::Both => left_min_deg.min(right_min_deg),
    };
    least < floor - FLOOR_TOLERANCE_DEG
}

/// The smallest transmission angle of the four joints over some sweep points (90 for none).
fn min_transmission(points: &[SweepPoint]) -> f64 {
    points
        .iter()
        .map(SweepPoint::min_transmission_deg)
        .fold(90.0, f64::min)
}

/// Max, RMS and location of the structural error, and the smallest transmission angle, of a sweep.
struct ErrorSummary {
    max_abs: f64,
    rms: f64,
    worst_inner: f64,
    min_transmission: f64,
}

impl ErrorSummary {
    fn of(points: &[SweepPoint]) -> ErrorSummary {
        let mut summary = ErrorSummary {
            max_abs: 0.0,
            rms: 0.0,
            worst_inner: points.first().map_or(0.0, |p| p.inner_deg),
            min_transmission: 90.0,
        };
        let mut sum_sq = 0.0;
        for p in points {
            let magnitude = p.error_deg.abs();
            if magnitude > summary.max_abs {
                summary.max_abs = magnitude;
                summary.worst_inner = p.inner_deg;
            }
            sum_sq += p.error_deg * p.error_deg;
        }
        summary.rms = (sum_sq / points.len().max(1) as f64).sqrt();
        summary.min_transmission = min_transmission(points);
        summary
    }
}

/// Ackermann outer angle (degrees) for an inner angle (degrees), eq. 30.
fn ackermann_deg(objective: &Objective, inner_deg: f64) -> f64 {
    objective
        .vehicle()
        .ackermann_outer_rad(inner_deg.to_radians())
        .to_degrees()
}

/// The pose and `delta_o` (degrees) at a left-wheel angle (degrees). Metrics may form angles; the
/// objective does not.
fn pose_at(linkage: &Linkage, left_deg: f64) -> (Pose, f64) {
    let (s, c) = left_deg.to_radians().sin_cos();
    let pose = linkage.pose(s, c);
    let right_deg = finite_angle(linkage.outer_deg(&pose));
    (pose, right_deg)
}

/// The structural error `eps = delta_o,Ack - delta_o` (eq. 31, degrees), wrapped into
/// (-180, 180]; the one definition the sweep and the trace rows share.
fn structural_error_deg(ackermann_outer_deg: f64, outer_deg: f64) -> f64 {
    finite_angle(wrap_deg(ackermann_outer_deg - outer_deg))
}

/// A non-finite angle (reachable only for designs whose squared lengths overflow) reads as 180.
fn finite_angle(angle: f64) -> f64 {
    if angle.is_finite() { angle } else { 180.0 }
}

fn finish_point(
    linkage: &Linkage,
    pose: &Pose,
    left_deg: f64,
    right_deg: f64,
    inner_deg: f64,
    outer_deg: f64,
    ackermann_outer_deg: f64,
) -> SweepPoint {
    SweepPoint {
        left_deg,
        right_deg,
        inner_deg,
        outer_deg,
        ackermann_outer_deg,
        error_deg: structural_error_deg(ackermann_outer_deg, outer_deg),
        transmission_deg: pose.transmission_angles_deg(linkage).map(finite_angle),
        closes: pose.closes(),
    }
}

/// A right turn marched from straight ahead: the left wheel driven to negative angles in steps of
/// [`RIGHT_TURN_STEP_DEG`], the right wheel's angle followed continuously, until the right wheel
/// reaches `-delta_i,max` (refined by bisection), a triangle stops closing (the lock, refined by
/// bisection), or the left wheel passes [`RIGHT_TURN_LIMIT_DEG`].
struct RightTurn {
    /// `(delta_i, -delta_o unwrapped)` at each step, from straight ahead to the end of the turn.
    samples: Vec<(f64, f64)>,
    /// The largest right-wheel (inner) angle reached.
    reach_deg: f64,
    /// True unless the right wheel reached `delta_i,max`.
    locks: bool,
    /// True when the last sample is a lock pose (a triangle about to stop closing).
    ends_at_lock: bool,
}

impl RightTurn {
    fn march(linkage: &Linkage, max_inner_deg: f64) -> RightTurn {
        let (straight, straight_outer) = pose_at(linkage, 0.0);
        let mut samples = vec![(0.0, -straight_outer)];
        let mut locks = true;
        let mut ends_at_lock = false;
        if straight.closes() {
            let steps = (RIGHT_TURN_LIMIT_DEG / RIGHT_TURN_STEP_DEG).round() as usize;
            for k in 1..=steps {
                let (previous_left, previous_inner) = *samples.last().expect("never empty");
                let left = -(k as f64) * RIGHT_TURN_STEP_DEG;
                let (pose, outer) = pose_at(linkage, left);
                let follow = |outer: f64| previous_inner - wrap_deg(outer + previous_inner);
                if !pose.closes() {
                    // The lock: `closed` always closes, `open` never.
                    let (mut closed, mut open) = (previous_left, left);
                    for _ in 0..BISECTION_STEPS {
                        let mid = 0.5 * (closed + open);
                        if pose_at(linkage, mid).0.closes() {
                            closed = mid;
                        } else {
                            open = mid;
                        }
                    }
                    samples.push((closed, follow(pose_at(linkage, closed).1)));
                    ends_at_lock = true;
                    break;
                }
                let inner = follow(outer);
                if inner >= max_inner_deg {
                    let (mut short, mut past) = (previous_left, left);
                    for _ in 0..BISECTION_STEPS {
                        let mid = 0.5 * (short + past);
                        if follow(pose_at(linkage, mid).1) >= max_inner_deg {
                            past = mid;
                        } else {
                            short = mid;
                        }
                    }
                    samples.push((past, follow(pose_at(linkage, past).1)));
                    locks = false;
                    break;
                }
                samples.push((left, inner));
            }
        }
        let reach_deg = samples.iter().map(|s| s.1).fold(0.0_f64, f64::max);
        RightTurn {
            samples,
            reach_deg: if locks { reach_deg } else { max_inner_deg },
            locks,
            ends_at_lock,
        }
    }

    /// The left-wheel angle at which the right wheel first stands at the inner angle `target`
    /// (degrees), found on the first marched step that brackets it (searching from `*from`, which
    /// is advanced: targets come in increasing order) by the Illinois variant of regula falsi.
    fn left_for_inner(&self, linkage: &Linkage, target: f64, from: &mut usize) -> f64 {
        while *from + 1 < self.samples.len() && self.samples[*from + 1].1 < target {
            *from += 1;
        }
        let (x0, y0) = self.samples[*from];
        if y0 >= target || *from + 1 == self.samples.len() {
            return x0;
        }
        let (x1, y1) = self.samples[*from + 1];
        if y1 == target {
            // The end of the march itself (the reach), which may be a lock pose.
            return x1;
        }
        let reference = y0;
        let inner_at = |left: f64| reference - wrap_deg(pose_at(linkage, left).1 + reference);
        let (mut lo, mut flo, mut hi, mut fhi) = (x0, y0 - target, x1, y1 - target);
        let mut side = 0;
        for _ in 0..BISECTION_STEPS {
            let x = (lo * fhi - hi * flo) / (fhi - flo);
            let fx = inner_at(x) - target;
            if fx == 0.0 || (hi - lo).abs() < 1e-13 {
                return x;
            }
            if (fx < 0.0) == (flo < 0.0) {
                lo = x;
                flo = fx;
                if side == -1 {
                    fhi *= 0.5;
                }
                side = -1;
            } else {
                hi = x;
                fhi = fx;
                if side == 1 {
                    flo *= 0.5;
                }
                side = 1;
            }
        }
        (lo * fhi - hi * flo) / (fhi - flo)
    }
}

/// [`Metrics::max_err_deg`] alone (degrees), for the many trace rows of a run: with
/// `turns = "left"` the left-turn sweep without the right turn's root search; with
/// `turns = "both"` the worse of both sweeps, exactly as [`evaluate`] reports it.
pub fn max_error_deg(objective: &Objective, x: &Design, points: usize) -> f64 {
    let linkage = objective.linkage(x);
    let points = points.max(2);
    match objective.settings().turns {
        Turns::Left => {
            let max_inner = objective.vehicle().max_inner_deg;
            (0..points)
                .map(|j| {
                    let inner_deg = max_inner * j as f64 / (points - 1) as f64;
                    let (_, outer_deg) = pose_at(&linkage, inner_deg);
                    structural_error_deg(ackermann_deg(objective, inner_deg), outer_deg).abs()
                })
                .fold(0.0, f64::max)
        }
        Turns::Both => {
            let sweep = sweep_linkage(objective, &linkage, points);
            let left = ErrorSummary::of(&sweep.left).max_abs;
            let right = ErrorSummary::of(&sweep.right).max_abs;
            objective_turns_error(objective, left, right)
        }
    }
}
