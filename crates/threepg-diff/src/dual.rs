//! Forward mode: dual numbers with `N` tangents.
//!
//! A [`Dual<N>`] is a value and the derivatives of that value with respect to `N` chosen inputs.
//! The value is computed by exactly the `f64` operations the `f64` model performs, so the value
//! part of a dual run is bitwise the `f64` run. Comparisons look at the value only; `select`
//! takes the whole dual of the branch chosen (value and tangents): the one-sided derivative
//! policy of `docs/gradients.md`.

use crate::partials as pd;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};
use threepg_core::Real;

/// A value with `N` directional derivatives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<const N: usize> {
    /// The value (the same bits as the `f64` model's).
    pub v: f64,
    /// The `N` derivatives of the value (tangents along the seed directions).
    pub d: [f64; N],
}

impl<const N: usize> Dual<N> {
    /// A constant (all tangents zero).
    #[inline(always)]
    pub fn constant(v: f64) -> Self {
        Self { v, d: [0.0; N] }
    }

    /// An input with tangent `e_k` (derivative 1 in slot `k`).
    pub fn variable(v: f64, k: usize) -> Self {
        let mut d = [0.0; N];
        d[k] = 1.0;
        Self { v, d }
    }

    /// A result with value `v` and tangent `p · self.d` (strong zero).
    #[inline(always)]
    fn chain1(v: f64, p: f64, a: &[f64; N]) -> Self {
        let mut d = [0.0; N];
        if p == 0.0 {
            return Self { v, d };
        }
        if p.is_finite() {
            for i in 0..N {
                d[i] = p * a[i];
            }
        } else {
            for i in 0..N {
                d[i] = pd::mul(p, a[i]);
            }
        }
        Self { v, d }
    }

    /// A result with value `v` and tangent `pa · a + pb · b` (strong zeros).
    #[inline(always)]
    fn chain2(v: f64, pa: f64, a: &[f64; N], pb: f64, b: &[f64; N]) -> Self {
        let mut d = [0.0; N];
        if pa.is_finite() && pb.is_finite() {
            for i in 0..N {
                d[i] = pa * a[i] + pb * b[i];
            }
            // a finite partial times a finite tangent is exact as a product; but a zero partial
            // times an infinite/NaN tangent must stay zero (strong zero), as in reverse mode
            if pa == 0.0 || pb == 0.0 {
                for i in 0..N {
                    d[i] = pd::mul(pa, a[i]) + pd::mul(pb, b[i]);
                }
            }
        } else {
            for i in 0..N {
                d[i] = pd::mul(pa, a[i]) + pd::mul(pb, b[i]);
            }
        }
        Self { v, d }
    }
}

impl<const N: usize> Add for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        let mut d = self.d;
        for (x, y) in d.iter_mut().zip(&o.d) {
            *x += y;
        }
        Self { v: self.v + o.v, d }
    }
}

impl<const N: usize> Sub for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        let mut d = self.d;
        for (x, y) in d.iter_mut().zip(&o.d) {
            *x -= y;
        }
        Self { v: self.v - o.v, d }
    }
}

impl<const N: usize> Mul for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        let (pa, pb) = pd::mul_ab(self.v, o.v);
        Self::chain2(self.v * o.v, pa, &self.d, pb, &o.d)
    }
}

impl<const N: usize> Div for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        let r = self.v / o.v;
        let (pa, pb) = pd::div(self.v, o.v, r);
        Self::chain2(r, pa, &self.d, pb, &o.d)
    }
}

impl<const N: usize> Neg for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        let mut d = self.d;
        for x in d.iter_mut() {
            *x = -*x;
        }
        Self { v: -self.v, d }
    }
}

impl<const N: usize> AddAssign for Dual<N> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

impl<const N: usize> SubAssign for Dual<N> {
    #[inline(always)]
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}

impl<const N: usize> Real for Dual<N> {
    type Mask = bool;

    #[inline(always)]
    fn cst(x: f64) -> Self {
        Self::constant(x)
    }
    #[inline(always)]
    fn first(self) -> f64 {
        self.v
    }
    #[inline(always)]
    fn exp(self) -> Self {
        let r = self.v.exp();
        Self::chain1(r, pd::exp(self.v, r), &self.d)
    }
    #[inline(always)]
    fn ln(self) -> Self {
        Self::chain1(self.v.ln(), pd::ln(self.v), &self.d)
    }
    #[inline(always)]
    fn powf(self, e: Self) -> Self {
        let r = Real::powf(self.v, e.v);
        let (px, pe) = pd::powf(self.v, e.v, r);
        Self::chain2(r, px, &self.d, pe, &e.d)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let r = self.v.sqrt();
        Self::chain1(r, pd::sqrt(self.v, r), &self.d)
    }
    #[inline(always)]
    fn sin(self) -> Self {
        Self::chain1(self.v.sin(), pd::sin(self.v), &self.d)
    }
    #[inline(always)]
    fn cos(self) -> Self {
        Self::chain1(self.v.cos(), pd::cos(self.v), &self.d)
    }
    #[inline(always)]
    fn acos(self) -> Self {
        Self::chain1(self.v.acos(), pd::acos(self.v), &self.d)
    }
    #[inline(always)]
    fn atan(self) -> Self {
        Self::chain1(self.v.atan(), pd::atan(self.v), &self.d)
    }
    #[inline(always)]
    fn acos_vector_libm(self) -> Self {
        Self::chain1(self.v.acos_vector_libm(), pd::acos(self.v), &self.d)
    }
    #[inline(always)]
    fn atan_vector_libm(self) -> Self {
        Self::chain1(self.v.atan_vector_libm(), pd::atan(self.v), &self.d)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Self::chain1(self.v.abs(), pd::abs(self.v), &self.d)
    }
    #[inline(always)]
    fn trunc(self) -> Self {
        Self::constant(self.v.trunc())
    }
    #[inline(always)]
    fn round(self) -> Self {
        Self::constant(self.v.round())
    }
    compare_by_value!();
    #[inline(always)]
    fn identical(self, o: Self) -> bool {
        self.v.to_bits() == o.v.to_bits() && self.d.iter().zip(&o.d).all(|(a, b)| a.to_bits() == b.to_bits())
    }
}
