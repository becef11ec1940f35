//! The scalars the interval chain ([`super::interval_chain`]) is written over: a plain
//! [`Interval`] (the *natural interval extension* of the model) and a [`Dual`], an interval with
//! an interval gradient with respect to the union design vector (forward-mode differentiation in
//! interval arithmetic), from which the *mean-value form* of docs/certify.md is built.
//!
//! # The maths
//!
//! A [`Dual`] `(V, G)` over a box `X` of designs encloses a function `u` on `X` when `u(x) in V`
//! and `grad u(x) in G` for every `x` in `X` (for a Lipschitz `u`: every element of its Clarke
//! generalized gradient, which is the gradient wherever `u` is differentiable). The rules are the
//! usual ones of forward differentiation with every product and sum taken in interval arithmetic:
//!
//! ```text
//! (u v)' = u' v + u v',  (u / v)' = (u' - (u/v) v') / v,  (u^2)' = 2 u u',
//! sqrt(u)' = u' / (2 sqrt u)   where u > 0 on the whole box, else the whole line,
//! max(u, c)' in hull(0, u')    (Lipschitz; exact where the box lies on one side of c),
//! (max(u, 0)^2)' = 2 max(u, 0) u',   (max(|u| - c, 0)^2)' = 2 max(|u| - c, 0) sign(u) u'  (c > 0)
//! ```
//!
//! each of which keeps the inclusion property (by the chain rule for Clarke gradients, whose
//! hulls interval arithmetic takes). A gradient that is not enclosed (a triangle that may not
//! close inside the box, where `sqrt` is not Lipschitz) is the whole line, and a mean-value form
//! built from it is the whole line too: useless, never wrong.
//!
//! With `G` enclosing the gradients over `X`, Lebourg's mean-value theorem gives, for any `m` in
//! `X`, `u(x) in u(m) + sum_i G_i (X_i - m_i)`: the mean-value form, whose overestimation shrinks
//! as the square of the box's width where the natural extension's shrinks only linearly.

use std::ops::{Add, Div, Mul, Neg, Sub};

use super::design::N_VARS;
use super::interval::Interval;

/// What the interval chain needs of a scalar (module docs): the field operations with the
/// inclusion property and the few functions the model takes.
pub trait Scalar:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// A constant of the problem (no dependence on the design).
    fn constant(value: Interval) -> Self;
    /// The value's enclosure.
    fn value(self) -> Interval;
    /// `u^2`.
    fn sqr(self) -> Self;
    /// `sqrt(max(u, 0))`, the model's root of a triangle's height.
    fn sqrt_pos(self) -> Self;
    /// `max(u, c)`.
    fn max_const(self, c: f64) -> Self;
    /// `max(u, 0)^2`, a penalty term (eqs. 13–14).
    fn pos_sq(self) -> Self;
    /// `max(|u| - c, 0)^2` for `c > 0`, a transmission-floor term.
    fn floor_sq(self, c: f64) -> Self;
    /// The value intersected with `[lo, hi]` (for quantities known to lie there, such as the
    /// components of a unit vector).
    fn clamp_to(self, lo: f64, hi: f64) -> Self;
    /// `(sin u, cos u)` of an angle `u` in degrees.
    fn sin_cos_deg(self) -> (Self, Self);
    /// The intersection of two enclosures of the same function (values and gradients); `self`
    /// where they do not meet (which rounding can cause only for values both hold exactly).
    fn meet(self, other: Self) -> Self;

    /// A point constant.
    fn point(value: f64) -> Self {
        Self::constant(Interval::point(value))
    }
    /// `c u` for a constant `c`.
    fn scale(self, c: f64) -> Self {
        Self::point(c) * self
    }
}

impl Scalar for Interval {
    fn constant(value: Interval) -> Self {
        value
    }
    fn value(self) -> Interval {
        self
    }
    fn sqr(self) -> Self {
        Interval::sqr(self)
    }
    fn sqrt_pos(self) -> Self {
        self.max_zero().sqrt()
    }
    fn max_const(self, c: f64) -> Self {
        if self.is_empty() {
            return self;
        }
        Interval {
            lo: self.lo.max(c),
            hi: self.hi.max(c),
        }
    }
    fn pos_sq(self) -> Self {
        self.max_zero().sqr()
    }
    fn floor_sq(self, c: f64) -> Self {
        (self.abs() - Interval::point(c)).max_zero().sqr()
    }
    fn clamp_to(self, lo: f64, hi: f64) -> Self {
        self.intersect(Interval::new(lo, hi))
    }
    fn sin_cos_deg(self) -> (Self, Self) {
        let radians = self.to_radians();
        (radians.sin(), radians.cos())
    }
    fn meet(self, other: Self) -> Self {
        let both = self.intersect(other);
        if both.is_empty() { self } else { both }
    }
}

/// An interval with an interval gradient with respect to the union design vector (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dual {
    /// The value's enclosure.
    pub v: Interval,
    /// The gradient's enclosure, one interval per entry of the union vector.
    pub g: [Interval; N_VARS],
}

const ZERO: Interval = Interval { lo: 0.0, hi: 0.0 };

impl Dual {
    /// The design variable `index` over the interval `value`: gradient the unit vector `e_index`.
    pub fn variable(value: Interval, index: usize) -> Dual {
        let mut g = [ZERO; N_VARS];
        g[index] = Interval::point(1.0);
        Dual { v: value, g }
    }

    fn map_g(self, f: impl Fn(Interval) -> Interval) -> [Interval; N_VARS] {
        self.g.map(f)
    }

    fn unknown_gradient(v: Interval) -> Dual {
        Dual {
            v,
            g: [Interval::ENTIRE; N_VARS],
        }
    }
}

impl Add for Dual {
    type Output = Dual;
    fn add(self, o: Dual) -> Dual {
        Dual {
            v: self.v + o.v,
            g: std::array::from_fn(|i| self.g[i] + o.g[i]),
        }
    }
}

impl Sub for Dual {
    type Output = Dual;
    fn sub(self, o: Dual) -> Dual {
        Dual {
            v: self.v - o.v,
            g: std::array::from_fn(|i| self.g[i] - o.g[i]),
        }
    }
}

impl Neg for Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        Dual {
            v: -self.v,
            g: self.map_g(|g| -g),
        }
    }
}

impl Mul for Dual {
    type Output = Dual;
    #[allow(clippy::suspicious_arithmetic_impl)] // the product rule
    fn mul(self, o: Dual) -> Dual {
        Dual {
            v: self.v * o.v,
            g: std::array::from_fn(|i| self.g[i] * o.v + o.g[i] * self.v),
        }
    }
}

impl Div for Dual {
    type Output = Dual;
    #[allow(clippy::suspicious_arithmetic_impl)] // the quotient rule
    fn div(self, o: Dual) -> Dual {
        let v = self.v / o.v;
        Dual {
            v,
            g: std::array::from_fn(|i| (self.g[i] - v * o.g[i]) / o.v),
        }
    }
}

impl Scalar for Dual {
    fn constant(value: Interval) -> Self {
        Dual {
            v: value,
            g: [ZERO; N_VARS],
        }
    }
    fn value(self) -> Interval {
        self.v
    }
    fn sqr(self) -> Self {
        let twice = Interval::point(2.0) * self.v;
        Dual {
            v: self.v.sqr(),
            g: self.map_g(|g| twice * g),
        }
    }
    fn sqrt_pos(self) -> Self {
        let v = self.v.max_zero().sqrt();
        if self.v.lo > 0.0 {
            let twice = Interval::point(2.0) * v;
            Dual {
                v,
                g: self.map_g(|g| g / twice),
            }
        } else {
            Dual::unknown_gradient(v)
        }
    }
    fn max_const(self, c: f64) -> Self {
        let v = Scalar::max_const(self.v, c);
        if self.v.lo > c {
            Dual { v, g: self.g }
        } else if self.v.hi < c {
            Dual::constant(v)
        } else {
            Dual {
                v,
                g: self.map_g(|g| g.hull(ZERO)),
            }
        }
    }
    fn pos_sq(self) -> Self {
        let twice = Interval::point(2.0) * self.v.max_zero();
        Dual {
            v: self.v.pos_sq(),
            g: self.map_g(|g| twice * g),
        }
    }
    fn floor_sq(self, c: f64) -> Self {
        let excess = (self.v.abs() - Interval::point(c)).max_zero();
        let sign = if self.v.lo > 0.0 {
            Interval::point(1.0)
        } else if self.v.hi < 0.0 {
            Interval::point(-1.0)
        } else {
            Interval::new(-1.0, 1.0)
        };
        let factor = Interval::point(2.0) * excess * sign;
        Dual {
            v: excess.sqr(),
            g: self.map_g(|g| factor * g),
        }
    }
    fn clamp_to(self, lo: f64, hi: f64) -> Self {
        Dual {
            v: self.v.clamp_to(lo, hi),
            g: self.g,
        }
    }
    fn sin_cos_deg(self) -> (Self, Self) {
        let (s, c) = self.v.sin_cos_deg();
        // d sin = cos du (radians), d cos = -sin du.
        let ds = self.map_g(|g| c * g.to_radians());
        let dc = self.map_g(|g| -(s * g.to_radians()));
        (Dual { v: s, g: ds }, Dual { v: c, g: dc })
    }
    fn meet(self, other: Self) -> Self {
        Dual {
            v: self.v.meet(other.v),
            g: std::array::from_fn(|i| self.g[i].meet(other.g[i])),
        }
    }
}

/// The mean-value form of docs/certify.md: `u(m) + sum_i G_i (X_i - m_i)`, an enclosure of `u`
/// over the box `x` given its value `at_mid` at the point `mid` of the box and its gradient's
/// enclosure `gradient` over the box.
pub fn mean_value(
    at_mid: Interval,
    gradient: &[Interval; N_VARS],
    x: &[Interval; N_VARS],
    mid: &[f64; N_VARS],
) -> Interval {
    let mut sum = at_mid;
    for i in 0..N_VARS {
        if x[i].lo == mid[i] && x[i].hi == mid[i] {
            continue; // a fixed or unused variable: no offset
        }
        sum = sum + gradient[i] * (x[i] - Interval::point(mid[i]));
    }
    sum
}
