//! The local partial derivatives of the elementary operations, shared by the forward
//! ([`crate::Dual`]) and reverse ([`crate::TapeVar`]) modes so that both apply exactly the same
//! derivative at every point, kinks and singular points included (see `docs/gradients.md`).
//!
//! Each function takes the operand values and the (already computed, bitwise f64) result and
//! returns the partials. Derivatives are multiplied with tangents/adjoints by [`mul`], which
//! treats an exact zero tangent/adjoint or an exact zero partial as a strong zero (`0·∞ = 0`).

/// `p · t`, with `0 · anything = 0` (strong zero): a quantity that does not depend on an input
/// does not get a NaN derivative from an infinite partial somewhere along the way.
#[inline(always)]
pub fn mul(p: f64, t: f64) -> f64 {
    if p == 0.0 || t == 0.0 {
        0.0
    } else {
        p * t
    }
}

/// `a · b`: (b, a).
#[inline(always)]
pub fn mul_ab(a: f64, b: f64) -> (f64, f64) {
    (b, a)
}

/// `a / b` = r: (1/b, −r/b), the second as `−r · (1/b)`: one division, not two (within an
/// ulp of `−r/b`).
#[inline(always)]
pub fn div(_a: f64, b: f64, r: f64) -> (f64, f64) {
    let inv = 1.0 / b;
    (inv, -r * inv)
}

/// `exp(x)` = r: r.
#[inline(always)]
pub fn exp(_x: f64, r: f64) -> f64 {
    r
}

/// `ln(x)`: 1/x.
#[inline(always)]
pub fn ln(x: f64) -> f64 {
    1.0 / x
}

/// `x^e` = r: (e·x^(e−1), r·ln x), i.e. ([`powf_x`], [`powf_e`]).
#[inline(always)]
pub fn powf(x: f64, e: f64, r: f64) -> (f64, f64) {
    (powf_x(x, e, r), powf_e(x, r))
}

/// `∂(x^e)/∂x`: computed as `e·r/x` where `x ≠ 0` and as `e·0^(e−1)` (0 for e > 1, ∞ for
/// e < 1, 1 for e = 1) at `x = 0`.
#[inline(always)]
pub fn powf_x(x: f64, e: f64, r: f64) -> f64 {
    if x != 0.0 {
        e * r / x
    } else {
        e * x.powf(e - 1.0)
    }
}

/// `∂(x^e)/∂e` = `r·ln x`, taken as 0 where r = 0 (the limit of `x^e ln x` as x → 0⁺ for
/// e > 0). Separate from [`powf_x`] so that reverse mode can skip the logarithm for a constant
/// exponent.
#[inline(always)]
pub fn powf_e(x: f64, r: f64) -> f64 {
    if r != 0.0 {
        r * x.ln()
    } else {
        0.0
    }
}

/// `sqrt(x)` = r: 1/(2r) (∞ at 0).
#[inline(always)]
pub fn sqrt(_x: f64, r: f64) -> f64 {
    0.5 / r
}

/// `sin(x)`: cos x.
#[inline(always)]
pub fn sin(x: f64) -> f64 {
    x.cos()
}

/// `cos(x)`: −sin x.
#[inline(always)]
pub fn cos(x: f64) -> f64 {
    -x.sin()
}

/// `acos(x)`: −1/√(1−x²) (−∞ at ±1).
#[inline(always)]
pub fn acos(x: f64) -> f64 {
    -1.0 / (1.0 - x * x).sqrt()
}

/// `atan(x)`: 1/(1 + x²).
#[inline(always)]
pub fn atan(x: f64) -> f64 {
    1.0 / (1.0 + x * x)
}

/// `|x|`: sign(x), with +1 at x = 0 (the right-hand derivative).
#[inline(always)]
pub fn abs(x: f64) -> f64 {
    if x < 0.0 {
        -1.0
    } else {
        1.0
    }
}
