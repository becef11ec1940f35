//! `M` of a built linkage, and whether it stays `ok`, without allocation: the metrics' dense sweep
//! ([`metrics::sweep_linkage`], docs/metrics.md) with only what the analysis reads kept, bit for
//! bit.
//!
//! A built linkage's sweep is the metrics' one: the left turn at `delta_i,j = j delta_i,max /
//! (n_s - 1)`, the structural error `eps_j = wrap(delta_oA(delta_i,j) - delta_o)` (eq. 31), and
//! with `turns = "both"` the right turn marched from straight ahead in steps of 0.25 deg of the
//! left wheel (to where the right wheel reaches `delta_i,max`, a triangle stops closing, or the
//! left wheel passes [`metrics::RIGHT_TURN_LIMIT_DEG`], each end refined by bisection), its
//! points at the right wheel's inner angles `iota_j = reach j / (n_s - 1)` found by the Illinois
//! variant of regula falsi on the marched bracket, `eps_j = wrap(delta_oA(-delta_o) + delta_i)`.
//! Everything that depends only on the objective (the sines and cosines of the left turn's and
//! the march's angles, the Ackermann angles of eq. 30 at the left turn's points) is computed once
//! per analysis, not per linkage; the left turn is solved [`LANES`] poses at a time (the same
//! arithmetic lane by lane as one at a time), the march's samples live in a fixed array, and the
//! transmission angles, which only the status with a floor reads, are formed only then.
//!
//! `M` needs the exact `eps` only where it is largest. The left turn's `delta_o` is read as
//! `(sin delta_o, cos delta_o)` (eq. 10 without an angle, [`Linkage::outer_sin_cos_lanes`]), so
//! `sin eps = sin delta_oA cos delta_o - cos delta_oA sin delta_o` and `cos eps` cost four
//! products, where `eps` itself costs an `atan2` and two wraps. Where `cos eps > 1/2` the key
//! `|sin eps|` is increasing in `|eps|` (slope at least 1 in radians), and both it and the
//! metrics' `eps` are exact to about 1e-15 (of a radian, and 1e-13 of a degree); so a point whose
//! key lies more than [`KEY_MARGIN`] below the largest key cannot hold the maximum. Those within
//! the margin, the points with `cos eps <= 1/2` or a non-finite value, and the straight-ahead
//! point (whose `delta_o` the status reads) are swept exactly: `M` is the metrics' to the bit, at
//! an `atan2` for a handful of the 401 points.
//!
//! `tests/tolerance_fast.rs` holds the result to [`metrics::sweep_linkage`]'s, bit for bit, on
//! random built linkages of every mechanism.

use super::super::kinematics::{LANES, Poses, wrap_deg};
use super::super::linkage::Pose;
use super::super::mechanism::Linkage;
use super::super::metrics::{FLOOR_TOLERANCE_DEG, RIGHT_TURN_LIMIT_DEG};
use super::super::objective::{Objective, Turns};
use super::super::vehicle::Vehicle;

/// The metrics' right-turn march step (degrees of the left wheel).
const RIGHT_TURN_STEP_DEG: f64 = 0.25;

/// The metrics' bisection steps of a right-turn crossing or lock.
const BISECTION_STEPS: usize = 52;

/// Steps of the march (360).
const MARCH_STEPS: usize = (RIGHT_TURN_LIMIT_DEG / RIGHT_TURN_STEP_DEG) as usize;

/// The dense sweep of one objective, ready for many built linkages.
#[derive(Debug, Clone)]
pub struct Sweeper {
    vehicle: Vehicle,
    points: usize,
    max_inner: f64,
    both: bool,
    floor: Option<f64>,
    /// Sines of the left turn's angles, in chunks of [`LANES`] (the tail padded with the last).
    left_sin: Vec<[f64; LANES]>,
    /// Their cosines.
    left_cos: Vec<[f64; LANES]>,
    /// `delta_oA` (degrees) at the left turn's angles.
    left_ackermann: Vec<f64>,
    /// `(sin, cos)` of those `delta_oA`.
    left_ackermann_sin_cos: Vec<(f64, f64)>,
    /// `(sin, cos)` of the march's left-wheel angles `-k 0.25` deg, `k = 0..=360`.
    march: Vec<(f64, f64)>,
}

/// What a sweep found: `M` and, when asked for, the status.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepOutcome {
    /// The largest `|eps|` over the turns the objective includes (degrees).
    pub max_abs_deg: f64,
    /// Whether the linkage is `ok` by the metrics' rules (false when not asked for).
    pub ok: bool,
}

/// A non-finite angle reads as 180 (the metrics' rule).
#[inline(always)]
fn finite_angle(angle: f64) -> f64 {
    if angle.is_finite() { angle } else { 180.0 }
}

/// How far below the largest `|sin eps|` a left-turn point's may lie and still be swept exactly
/// (module docs): far above the rounding of either (about 1e-15), far below the spacing of the
/// errors of neighbouring points near a maximum.
const KEY_MARGIN: f64 = 1e-10;

thread_local! {
    /// The left turn's points not swept exactly at once: `(|sin eps|, j, sin delta_o, cos delta_o)`.
    static SCRATCH: std::cell::RefCell<Vec<(f64, usize, f64, f64)>> =
        const { std::cell::RefCell::new(Vec::new()) };
}

/// The right-turn march (the metrics' `RightTurn`), its samples in a fixed array.
struct March {
    /// `(delta_i, -delta_o unwrapped)` at each step (the metrics' samples).
    samples: [(f64, f64); MARCH_STEPS + 1],
    /// `delta_o` (degrees, as [`pose_at`] reads it) at each step.
    outer: [f64; MARCH_STEPS + 1],
    len: usize,
    reach_deg: f64,
    ends_at_lock: bool,
}

impl Sweeper {
    /// The sweep of `objective`'s settings (its `sweep_points`, turns and floor).
    pub fn new(objective: &Objective) -> Sweeper {
        let settings = objective.settings();
        let vehicle = *objective.vehicle();
        let points = settings.sweep_points.max(2);
        let max_inner = vehicle.max_inner_deg;
        let chunks = points.div_ceil(LANES);
        let mut left_sin = vec![[0.0; LANES]; chunks];
        let mut left_cos = vec![[0.0; LANES]; chunks];
        let mut left_ackermann = Vec::with_capacity(points);
        for i in 0..chunks * LANES {
            let j = i.min(points - 1);
            let left_deg = max_inner * j as f64 / (points - 1) as f64;
            let (s, c) = left_deg.to_radians().sin_cos();
            (
                left_sin[i / LANES][i % LANES],
                left_cos[i / LANES][i % LANES],
            ) = (s, c);
            if i < points {
                left_ackermann.push(ackermann_deg(&vehicle, left_deg));
            }
        }
        // Straight ahead the metrics solve at `0.0`, not at `-0.0` (whose sine is `-0.0`).
        let march = (0..=MARCH_STEPS)
            .map(|k| match k {
                0 => 0.0_f64.to_radians().sin_cos(),
                k => (-(k as f64) * RIGHT_TURN_STEP_DEG).to_radians().sin_cos(),
            })
            .collect();
        let left_ackermann_sin_cos = left_ackermann
            .iter()
            .map(|a: &f64| a.to_radians().sin_cos())
            .collect();
        Sweeper {
            vehicle,
            left_ackermann_sin_cos,
            points,
            max_inner,
            both: settings.turns == Turns::Both,
            floor: objective.min_transmission_deg(),
            left_sin,
            left_cos,
            left_ackermann,
            march,
        }
    }

    /// `M` of `linkage` over the objective's turns, and (when `status`) whether it is `ok`
    /// (`tolerance::error_of`, the same bits).
    pub fn sweep(&self, linkage: &Linkage, status: bool) -> SweepOutcome {
        let floor = if status { self.floor } else { None };
        let mut max_abs = 0.0_f64;
        let mut closes = true;
        let mut straight_outer = 0.0;
        // The least transmission angle over the left turn (only with a floor).
        let mut left_min = 90.0_f64;
        SCRATCH.with_borrow_mut(|scratch| {
            scratch.clear();
            // The largest key of the points not yet swept exactly.
            let mut key_max = f64::NEG_INFINITY;
            for (chunk, (sin, cos)) in self.left_sin.iter().zip(&self.left_cos).enumerate() {
                let poses = linkage.poses(sin, cos);
                let (s, c) = linkage.outer_sin_cos_lanes(&poses.c2x, &poses.c2y);
                for l in 0..LANES {
                    let j = chunk * LANES + l;
                    if j >= self.points {
                        break;
                    }
                    closes &= poses.g.iter().all(|g| g[l] <= 0.0);
                    if floor.is_some() {
                        left_min = left_min.min(min_transmission(linkage, &pose_of(&poses, l)));
                    }
                    // `(sin eps, cos eps)` from those of `delta_oA` and `delta_o`.
                    let (sa, ca) = self.left_ackermann_sin_cos[j];
                    let sin_error = sa * c[l] - ca * s[l];
                    let cos_error = ca * c[l] + sa * s[l];
                    // (A NaN is not near.)
                    let near = cos_error > 0.5 && sin_error.is_finite();
                    if j == 0 || !near {
                        let (error, right_deg) = self.left_error(j, s[l], c[l]);
                        if j == 0 {
                            straight_outer = right_deg;
                        }
                        max_abs = max_abs.max(error.abs());
                    } else {
                        let key = sin_error.abs();
                        key_max = key_max.max(key);
                        scratch.push((key, j, s[l], c[l]));
                    }
                }
            }
            // Only the points whose key is within the margin of the largest can hold `M`.
            for &(key, j, s, c) in scratch.iter() {
                if key >= key_max - KEY_MARGIN {
                    max_abs = max_abs.max(self.left_error(j, s, c).0.abs());
                }
            }
        });
        let mut right_min = 90.0_f64;
        if self.both {
            let march = self.march(linkage);
            let reach = march.reach_deg.clamp(0.0, self.max_inner);
            let lock_left = march.samples[march.len - 1].0;
            let mut from = 0;
            // The least transmission angle before the last point, and at it.
            let mut last_min = 90.0_f64;
            let mut last_left = f64::NAN;
            for j in 0..self.points {
                let inner_deg = reach * j as f64 / (self.points - 1) as f64;
                let (left_deg, right_deg) =
                    self.left_for_inner(&march, linkage, inner_deg, &mut from);
                let ackermann = ackermann_deg(&self.vehicle, -right_deg);
                let error = finite_angle(wrap_deg(ackermann - (-left_deg)));
                max_abs = max_abs.max(error.abs());
                if floor.is_some() {
                    right_min = right_min.min(last_min);
                    last_min = min_transmission(linkage, &pose_at(linkage, left_deg).0);
                    last_left = left_deg;
                }
            }
            // The reachable part: all but a final lock pose (`Sweep::right_reachable`).
            if floor.is_some() && !(march.ends_at_lock && last_left == lock_left && self.points > 1)
            {
                right_min = right_min.min(last_min);
            }
        }
        let ok = status
            && closes
            && straight_outer.abs() <= 90.0
            && !floor.is_some_and(|floor| {
                let least = if self.both {
                    left_min.min(right_min)
                } else {
                    left_min
                };
                least < floor - FLOOR_TOLERANCE_DEG
            });
        SweepOutcome {
            max_abs_deg: max_abs,
            ok,
        }
    }

    /// `eps` and `delta_o` (degrees) at left-turn point `j`, from `(sin, cos)` of its `delta_o`,
    /// as the metrics form them.
    #[inline(always)]
    fn left_error(&self, j: usize, s: f64, c: f64) -> (f64, f64) {
        let right_deg = finite_angle(wrap_deg(s.atan2(c).to_degrees()));
        (
            finite_angle(wrap_deg(self.left_ackermann[j] - right_deg)),
            right_deg,
        )
    }

    /// The pose and `delta_o` at march step `k`.
    #[inline(always)]
    fn march_pose(&self, linkage: &Linkage, k: usize) -> (Pose, f64) {
        let (s, c) = self.march[k];
        let pose = linkage.pose(s, c);
        (pose, finite_angle(linkage.outer_deg(&pose)))
    }

    /// The metrics' `RightTurn::march`.
    fn march(&self, linkage: &Linkage) -> March {
        let (straight, straight_outer) = self.march_pose(linkage, 0);
        let mut march = March {
            samples: [(0.0, 0.0); MARCH_STEPS + 1],
            outer: [0.0; MARCH_STEPS + 1],
            len: 1,
            reach_deg: 0.0,
            ends_at_lock: false,
        };
        march.samples[0] = (0.0, -straight_outer);
        march.outer[0] = straight_outer;
        let mut locks = true;
        if straight.closes() {
            for k in 1..=MARCH_STEPS {
                let (previous_left, previous_inner) = march.samples[march.len - 1];
                let left = -(k as f64) * RIGHT_TURN_STEP_DEG;
                let (pose, outer) = self.march_pose(linkage, k);
                let follow = |outer: f64| previous_inner - wrap_deg(outer + previous_inner);
                if !pose.closes() {
                    let (mut closed, mut open) = (previous_left, left);
                    for _ in 0..BISECTION_STEPS {
                        let mid = 0.5 * (closed + open);
                        if pose_at(linkage, mid).0.closes() {
                            closed = mid;
                        } else {
                            open = mid;
                        }
                    }
                    let outer = pose_at(linkage, closed).1;
                    march.samples[march.len] = (closed, follow(outer));
                    march.outer[march.len] = outer;
                    march.len += 1;
                    march.ends_at_lock = true;
                    break;
                }
                let inner = follow(outer);
                if inner >= self.max_inner {
                    let (mut short, mut past) = (previous_left, left);
                    for _ in 0..BISECTION_STEPS {
                        let mid = 0.5 * (short + past);
                        if follow(pose_at(linkage, mid).1) >= self.max_inner {
                            past = mid;
                        } else {
                            short = mid;
                        }
                    }
                    let outer = pose_at(linkage, past).1;
                    march.samples[march.len] = (past, follow(outer));
                    march.outer[march.len] = outer;
                    march.len += 1;
                    locks = false;
                    break;
                }
                march.samples[march.len] = (left, inner);
                march.outer[march.len] = outer;
                march.len += 1;
            }
        }
        let reach = march.samples[..march.len]
            .iter()
            .map(|s| s.1)
            .fold(0.0_f64, f64::max);
        march.reach_deg = if locks { reach } else { self.max_inner };
        march
    }

    /// The metrics' `RightTurn::left_for_inner`, with `delta_o` there (degrees; where the root
    /// search evaluated it last, or the march did, not solved again).
    fn left_for_inner(
        &self,
        march: &March,
        linkage: &Linkage,
        target: f64,
        from: &mut usize,
    ) -> (f64, f64) {
        let samples = &march.samples[..march.len];
        while *from + 1 < samples.len() && samples[*from + 1].1 < target {
            *from += 1;
        }
        let (x0, y0) = samples[*from];
        if y0 >= target || *from + 1 == samples.len() {
            return (x0, march.outer[*from]);
        }
        let (x1, y1) = samples[*from + 1];
        if y1 == target {
            return (x1, march.outer[*from + 1]);
        }
        let reference = y0;
        let (mut lo, mut flo, mut hi, mut fhi) = (x0, y0 - target, x1, y1 - target);
        let mut side = 0;
        for _ in 0..BISECTION_STEPS {
            let x = (lo * fhi - hi * flo) / (fhi - flo);
            let outer = pose_at(linkage, x).1;
            let fx = reference - wrap_deg(outer + reference) - target;
            if fx == 0.0 || (hi - lo).abs() < 1e-13 {
                return (x, outer);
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
        let x = (lo * fhi - hi * flo) / (fhi - flo);
        (x, pose_at(linkage, x).1)
    }
}

/// Ackermann outer angle (degrees) for an inner angle (degrees), eq. 30.
#[inline(always)]
fn ackermann_deg(vehicle: &Vehicle, inner_deg: f64) -> f64 {
    vehicle
        .ackermann_outer_rad(inner_deg.to_radians())
        .to_degrees()
}

/// The pose and `delta_o` (degrees) at a left-wheel angle (degrees), as the metrics form them.
#[inline(always)]
fn pose_at(linkage: &Linkage, left_deg: f64) -> (Pose, f64) {
    let (s, c) = left_deg.to_radians().sin_cos();
    let pose = linkage.pose(s, c);
    (pose, finite_angle(linkage.outer_deg(&pose)))
}

/// Lane `l` of `poses` as a [`Pose`] (as [`Linkage::pose`] forms it).
#[inline(always)]
fn pose_of(poses: &Poses<LANES>, l: usize) -> Pose {
    use nalgebra::Vector2;
    Pose {
        c1: Vector2::new(poses.c1x[l], poses.c1y[l]),
        m1: Vector2::new(poses.m1x[l], poses.m1y[l]),
        m2: Vector2::new(poses.m2x[l], poses.m2y[l]),
        c2: Vector2::new(poses.c2x[l], poses.c2y[l]),
        constraints: poses.g.map(|g| g[l]),
    }
}

/// The least transmission angle of a pose, as a sweep point records it (degrees).
#[inline(always)]
fn min_transmission(linkage: &Linkage, pose: &Pose) -> f64 {
    pose.transmission_angles_deg(linkage)
        .map(finite_angle)
        .iter()
        .copied()
        .fold(90.0, f64::min)
}
