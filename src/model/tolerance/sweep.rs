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
//! per analysis, not per linkage; the left turn and the march are solved [`LANES`] poses at a time
//! (the same arithmetic lane by lane as one at a time), the march's samples live in a fixed array,
//! and the transmission angles, which only the status with a floor reads, are formed only then.
//! The right turn's root searches are independent once their brackets are found (in order, as the
//! metrics find them): they run [`LANES`] side by side through the lane chain, each lane taking
//! exactly the scalar search's steps (the same regula-falsi point, pose and stopping rule; a lane
//! whose search ends takes the next point's), so every root is the metrics' to the bit.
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
    /// Sines of the march's left-wheel angles `-k 0.25` deg, `k = 0..=360`, in chunks of
    /// [`LANES`] (the tail padded with the last).
    march_sin: Vec<[f64; LANES]>,
    /// Their cosines.
    march_cos: Vec<[f64; LANES]>,
}

/// What a sweep found: `M` and, when asked for, the status.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepOutcome {
    /// The largest `|eps|` over the turns the objective includes (degrees).
    pub max_abs_deg: f64,
    /// Whether the linkage is `ok` by the metrics' rules (false when not asked for).
    pub ok: bool,
}

/// [`wrap_deg`] to the bit without its `fmod` for the angles a sweep meets: with `a = angle + 180`
/// in `[0, 360)` the remainder `a mod 360` is `a` itself, in `[360, 720)` it is `a - 360`, which
/// the subtraction forms exactly (Sterbenz's lemma; `fmod` is exact too); anything else (a NaN
/// too) goes to [`wrap_deg`].
#[inline(always)]
fn wrap(angle: f64) -> f64 {
    let a = angle + 180.0;
    let r = if (0.0..360.0).contains(&a) {
        a
    } else if (360.0..720.0).contains(&a) {
        a - 360.0
    } else {
        return wrap_deg(angle);
    };
    let wrapped = r - 180.0;
    if wrapped <= -180.0 {
        wrapped + 360.0
    } else {
        wrapped
    }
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

/// The right turn's points `(delta_i, delta_o)` and its root searches by point.
type RightScratch = (Vec<(f64, f64)>, Vec<(usize, Search)>);

thread_local! {
    /// The right turn's [`RightScratch`], reused from linkage to linkage.
    static RIGHT: std::cell::RefCell<RightScratch> =
        const { std::cell::RefCell::new((Vec::new(), Vec::new())) };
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
        let march_chunks = (MARCH_STEPS + 1).div_ceil(LANES);
        let mut march_sin = vec![[0.0; LANES]; march_chunks];
        let mut march_cos = vec![[0.0; LANES]; march_chunks];
        for i in 0..march_chunks * LANES {
            let (s, c) = match i.min(MARCH_STEPS) {
                0 => 0.0_f64.to_radians().sin_cos(),
                k => (-(k as f64) * RIGHT_TURN_STEP_DEG).to_radians().sin_cos(),
            };
            (
                march_sin[i / LANES][i % LANES],
                march_cos[i / LANES][i % LANES],
            ) = (s, c);
        }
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
            march_sin,
            march_cos,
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
            let lock_left = march.samples[march.len - 1].0;
            // The least transmission angle before the last point, and at it.
            let mut last_min = 90.0_f64;
            let mut last_left = f64::NAN;
            RIGHT.with_borrow_mut(|(roots, searches)| {
                self.right_roots(&march, linkage, roots, searches);
                for &(left_deg, right_deg) in roots.iter() {
                    max_abs = max_abs.max(right_error(&self.vehicle, left_deg, right_deg).abs());
                    if floor.is_some() {
                        right_min = right_min.min(last_min);
                        last_min = min_transmission(linkage, &pose_at(linkage, left_deg).0);
                        last_left = left_deg;
                    }
                }
            });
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
        let right_deg = finite_angle(wrap(s.atan2(c).to_degrees()));
        (
            finite_angle(wrap(self.left_ackermann[j] - right_deg)),
            right_deg,
        )
    }

    /// Whether the poses of the march's chunk `index` close, and their `(sin, cos)` of
    /// `delta_o`: [`LANES`] steps solved at once, each lane as [`pose_at`] solves it.
    #[inline(always)]
    fn march_chunk(&self, linkage: &Linkage, index: usize) -> MarchChunk {
        let poses = linkage.poses(&self.march_sin[index], &self.march_cos[index]);
        let (sin, cos) = linkage.outer_sin_cos_lanes(&poses.c2x, &poses.c2y);
        MarchChunk {
            index,
            closes: std::array::from_fn(|l| poses.g.iter().all(|g| g[l] <= 0.0)),
            sin,
            cos,
        }
    }

    /// Whether the pose at march step `k` closes, and its `delta_o` (degrees, as [`pose_at`]
    /// reads it), from the chunk holding `k` (solved when `chunk` holds another).
    #[inline(always)]
    fn march_pose(&self, linkage: &Linkage, chunk: &mut MarchChunk, k: usize) -> (bool, f64) {
        if chunk.index != k / LANES {
            *chunk = self.march_chunk(linkage, k / LANES);
        }
        let l = k % LANES;
        let outer = finite_angle(wrap(chunk.sin[l].atan2(chunk.cos[l]).to_degrees()));
        (chunk.closes[l], outer)
    }

    /// The metrics' `RightTurn::march`.
    fn march(&self, linkage: &Linkage) -> March {
        let mut chunk = self.march_chunk(linkage, 0);
        let (straight_closes, straight_outer) = self.march_pose(linkage, &mut chunk, 0);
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
        if straight_closes {
            for k in 1..=MARCH_STEPS {
                let (previous_left, previous_inner) = march.samples[march.len - 1];
                let left = -(k as f64) * RIGHT_TURN_STEP_DEG;
                let (closes, outer) = self.march_pose(linkage, &mut chunk, k);
                let follow = |outer: f64| previous_inner - wrap(outer + previous_inner);
                if !closes {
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

    /// The right turn's points `(delta_i, delta_o)` (degrees) into `roots`: the metrics'
    /// `RightTurn::left_for_inner` at each `iota_j`, with `delta_o` where the root search evaluated
    /// it last (or the march did), not solved again. The brackets are found in order (as the
    /// metrics advance theirs); the root searches, independent of one another, then run
    /// [`LANES`] at a time through the mechanism's lane chain, a lane taking the next search as
    /// soon as its own ends. Each lane's steps are the scalar search's, value for value: the
    /// same regula-falsi point, the same pose, the same stopping rule.
    fn right_roots(
        &self,
        march: &March,
        linkage: &Linkage,
        roots: &mut Vec<(f64, f64)>,
        searches: &mut Vec<(usize, Search)>,
    ) {
        roots.clear();
        searches.clear();
        let reach = march.reach_deg.clamp(0.0, self.max_inner);
        let mut from = 0;
        for j in 0..self.points {
            let target = reach * j as f64 / (self.points - 1) as f64;
            match march.bracket(target, &mut from) {
                Ok(root) => roots.push(root),
                Err(search) => {
                    roots.push((f64::NAN, f64::NAN));
                    searches.push((j, search));
                }
            }
        }
        let mut lanes: [Option<(usize, Search)>; LANES] = [None; LANES];
        let mut next = 0;
        loop {
            for lane in lanes.iter_mut().filter(|lane| lane.is_none()) {
                if let Some(&search) = searches.get(next) {
                    *lane = Some(search);
                    next += 1;
                }
            }
            if lanes.iter().all(Option::is_none) {
                break;
            }
            let mut x = [0.0; LANES];
            let mut sin = [0.0; LANES];
            let mut cos = [1.0; LANES];
            for l in 0..LANES {
                if let Some((_, search)) = &lanes[l] {
                    x[l] = search.point();
                    (sin[l], cos[l]) = x[l].to_radians().sin_cos();
                }
            }
            let poses = linkage.poses(&sin, &cos);
            let (s, c) = linkage.outer_sin_cos_lanes(&poses.c2x, &poses.c2y);
            for l in 0..LANES {
                let Some((j, search)) = &mut lanes[l] else {
                    continue;
                };
                let outer = finite_angle(wrap(s[l].atan2(c[l]).to_degrees()));
                if search.step(x[l], outer) {
                    roots[*j] = (x[l], outer);
                    lanes[l] = None;
                } else if search.steps == BISECTION_STEPS {
                    let x = search.point();
                    roots[*j] = (x, pose_at(linkage, x).1);
                    lanes[l] = None;
                }
            }
        }
    }

    /// The right turn's points `(delta_i, eps)` (degrees) of `linkage`, as [`Sweeper::sweep`]
    /// finds them (empty with `turns = "left"`); for tests against the metrics' sweep.
    pub fn right_turn(&self, linkage: &Linkage) -> Vec<(f64, f64)> {
        if !self.both {
            return Vec::new();
        }
        let march = self.march(linkage);
        let (mut roots, mut searches) = (Vec::new(), Vec::new());
        self.right_roots(&march, linkage, &mut roots, &mut searches);
        roots
            .iter()
            .map(|&(left_deg, right_deg)| {
                (left_deg, right_error(&self.vehicle, left_deg, right_deg))
            })
            .collect()
    }
}

impl March {
    /// The start of the metrics' `RightTurn::left_for_inner` for the inner angle `target`: the
    /// marched step that brackets it (searched from `*from`, which is advanced), and either the
    /// point itself where no search is needed or the search on that step.
    fn bracket(&self, target: f64, from: &mut usize) -> Result<(f64, f64), Search> {
        let samples = &self.samples[..self.len];
        while *from + 1 < samples.len() && samples[*from + 1].1 < target {
            *from += 1;
        }
        let (x0, y0) = samples[*from];
        if y0 >= target || *from + 1 == samples.len() {
            return Ok((x0, self.outer[*from]));
        }
        let (x1, y1) = samples[*from + 1];
        if y1 == target {
            return Ok((x1, self.outer[*from + 1]));
        }
        Err(Search {
            lo: x0,
            flo: y0 - target,
            hi: x1,
            fhi: y1 - target,
            side: 0,
            reference: y0,
            target,
            steps: 0,
        })
    }
}

/// One right-turn root search (the Illinois variant of regula falsi of the metrics'
/// `RightTurn::left_for_inner`) between its steps.
#[derive(Debug, Clone, Copy)]
struct Search {
    lo: f64,
    flo: f64,
    hi: f64,
    fhi: f64,
    side: i8,
    /// The inner angle at the start of the bracket, which the wrap follows.
    reference: f64,
    target: f64,
    /// Steps taken (the scalar loop's counter).
    steps: usize,
}

impl Search {
    /// The regula-falsi point of the bracket.
    #[inline(always)]
    fn point(&self) -> f64 {
        (self.lo * self.fhi - self.hi * self.flo) / (self.fhi - self.flo)
    }

    /// One step at the point `x` (from [`Search::point`]) with `delta_o` there: true when the
    /// search ends at `x`, else the bracket narrowed.
    #[inline(always)]
    fn step(&mut self, x: f64, outer: f64) -> bool {
        let fx = self.reference - wrap(outer + self.reference) - self.target;
        if fx == 0.0 || (self.hi - self.lo).abs() < 1e-13 {
            return true;
        }
        if (fx < 0.0) == (self.flo < 0.0) {
            self.lo = x;
            self.flo = fx;
            if self.side == -1 {
                self.fhi *= 0.5;
            }
            self.side = -1;
        } else {
            self.hi = x;
            self.fhi = fx;
            if self.side == 1 {
                self.flo *= 0.5;
            }
            self.side = 1;
        }
        self.steps += 1;
        false
    }
}

/// The poses of one chunk of the march (see [`Sweeper::march_chunk`]).
struct MarchChunk {
    index: usize,
    closes: [bool; LANES],
    sin: [f64; LANES],
    cos: [f64; LANES],
}

/// A right-turn point's `eps = wrap(delta_oA(-delta_o) + delta_i)` (degrees), as the metrics form it.
#[inline(always)]
fn right_error(vehicle: &Vehicle, left_deg: f64, right_deg: f64) -> f64 {
    let ackermann = ackermann_deg(vehicle, -right_deg);
    finite_angle(wrap(ackermann - (-left_deg)))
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
