//! [`Lanes<N>`]: `N` runs in lockstep, one per lane of a vector of `f64` (or of `f32` with the
//! [`Single`] kernel).
//!
//! Arithmetic, comparisons, selection, `sqrt`, `abs` are written as plain loops over the lanes,
//! which LLVM turns into SIMD instructions of whatever width the code is compiled for: SSE2 on
//! the default x86-64 target, AVX2 or AVX-512 with `-C target-cpu=...`, and, with the
//! [`Vector`] kernel in any build, AVX2 + FMA or AVX-512 chosen at run time for the whole month
//! step ([`Real::vectorized`], [`crate::kernels::with_isa`]). They are IEEE-exact, so the
//! result of a lane does not depend on the width or the instruction set.
//!
//! The elementary functions (`exp`, `ln`, `powf`, `sin`, `cos`, `acos`, `atan`) come from the
//! [`MathKernel`] `K` of the type:
//!
//! * [`Libm`] (the default type parameter): the scalar C library per lane, the same kernel as
//!   the `f64` path, so a lane of a batch computes bit for bit what a scalar `f64` run computes.
//! * [`Vector`]: the branch-free vector kernels of [`crate::kernels`] for `exp`, `ln`, `powf`
//!   (glibc's algorithms and bits; `sin`, `cos`, `acos`, `atan` stay per-lane C library calls).
//!   A lane's result does not depend on `N` or on the lane (use `Lanes<1, Vector>` for a
//!   one-run path with the same results); it is the `f64` path's where
//!   [`crate::kernels::agrees_with_libm`].
//! * [`Single`]: the runs in IEEE single precision (float32): inputs, state and arithmetic in
//!   `f32`, twice the lanes per vector register; `exp`, `ln`, `powf` computed in double by the
//!   vector kernels and rounded to `f32` (so float32's correctly rounded result but for rare
//!   double roundings). Its error against the `f64` model is measured on every reference case
//!   (docs/single-precision.md).

#![allow(clippy::needless_range_loop)] // indexed lane loops are what LLVM vectorises best

use std::fmt::Debug;
use std::marker::PhantomData;
use std::ops::{Add, AddAssign, BitAnd, BitOr, BitXor, Div, Mul, Neg, Not, Sub, SubAssign};
use threepg_core::real::Block;
use threepg_core::{Mask, Real};

/// The number in a lane: `f64`, or `f32` for [`Single`].
pub trait Float:
    Copy
    + Debug
    + PartialEq
    + PartialOrd
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// Its bits, the lane type of the masks of its comparisons.
    type Bits: Bits;
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// `x` rounded to this type (to nearest).
    fn from_f64(x: f64) -> Self;
    /// The value as `f64` (exact).
    fn to_f64(self) -> f64;
    /// The IEEE bits.
    fn to_bits(self) -> Self::Bits;
    /// The number with the IEEE bits `b`.
    fn from_bits(b: Self::Bits) -> Self;
    /// Square root (IEEE, correctly rounded).
    fn sqrt(self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// Truncation toward zero.
    fn trunc(self) -> Self;
    /// Rounding half away from zero.
    fn round(self) -> Self;
    /// Whether it is a NaN.
    fn is_nan(self) -> bool;
}

/// The bits of a [`Float`]: the lane of a [`LaneMask`] (all set: true, all clear: false).
pub trait Bits:
    Copy
    + Debug
    + Eq
    + BitAnd<Output = Self>
    + BitOr<Output = Self>
    + BitXor<Output = Self>
    + Not<Output = Self>
    + Send
    + Sync
    + 'static
{
    /// All bits clear (false).
    const ZERO: Self;
}

macro_rules! float {
    ($f:ident, $b:ident) => {
        impl Bits for $b {
            const ZERO: Self = 0;
        }
        impl Float for $f {
            type Bits = $b;
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            #[inline(always)]
            fn from_f64(x: f64) -> Self {
                x as $f
            }
            #[inline(always)]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn to_bits(self) -> $b {
                $f::to_bits(self)
            }
            #[inline(always)]
            fn from_bits(b: $b) -> Self {
                $f::from_bits(b)
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                $f::sqrt(self)
            }
            #[inline(always)]
            fn abs(self) -> Self {
                $f::abs(self)
            }
            #[inline(always)]
            fn trunc(self) -> Self {
                $f::trunc(self)
            }
            #[inline(always)]
            fn round(self) -> Self {
                $f::round(self)
            }
            #[inline(always)]
            fn is_nan(self) -> bool {
                $f::is_nan(self)
            }
        }
    };
}
float!(f64, u64);
float!(f32, u32);

/// The elementary functions of [`Lanes`]: which implementation computes `exp`, `ln`, `powf`, ...
pub trait MathKernel: Copy + Debug + PartialEq + Send + Sync + 'static {
    /// The number of a lane.
    type F: Float;
    /// Lane-wise `exp`.
    fn exp<const N: usize>(x: &[Self::F; N]) -> [Self::F; N];
    /// Lane-wise natural logarithm.
    fn ln<const N: usize>(x: &[Self::F; N]) -> [Self::F; N];
    /// Lane-wise `x ** y` (C `pow`).
    fn powf<const N: usize>(x: &[Self::F; N], y: &[Self::F; N]) -> [Self::F; N];
    /// Runs a hot block of the model ([`Real::vectorized`]): as it is for [`Libm`], whose
    /// per-lane C library calls gain nothing from wider instructions; compiled for AVX-512 or
    /// AVX2 + FMA where the CPU has them for [`Vector`] ([`crate::kernels::with_isa`]).
    #[inline(always)]
    fn vectorized<B: Block>(block: B) -> B::Output {
        block.run()
    }
    /// `sin`, `cos`, `acos`, `atan`: the C library's `f64` function per lane in every kernel
    /// ([`Single`]: on the value widened to `f64`, the result rounded to `f32`).
    #[inline]
    fn map<const N: usize>(x: &[Self::F; N], f: fn(f64) -> f64) -> [Self::F; N] {
        x.map(|v| Self::F::from_f64(f(v.to_f64())))
    }
}

/// The C library per lane: bitwise the kernel of the scalar `f64` path (and of r3PG).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Libm;

/// The branch-free vector kernels of [`crate::kernels`] (glibc's bits, one kernel for every lane,
/// width and AVX2 / AVX-512 CPU).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Vector;

/// Single precision (float32) lanes: arithmetic in `f32`; `ln` by the vector kernel of
/// [`crate::kernels`] on the values widened to `f64`, rounded to `f32`; `exp` and `powf` by
/// [`crate::kernels::exp_single`] and [`crate::kernels::pow_single`] (`e^x` and `e^(y ln x)`
/// in double without tables, rounded). One kernel for every lane, width
/// and AVX2 / AVX-512 CPU, so the results do not depend on them either.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Single;

impl MathKernel for Libm {
    type F = f64;
    #[inline]
    fn exp<const N: usize>(x: &[f64; N]) -> [f64; N] {
        x.map(f64::exp)
    }
    #[inline]
    fn ln<const N: usize>(x: &[f64; N]) -> [f64; N] {
        x.map(f64::ln)
    }
    #[inline]
    fn powf<const N: usize>(x: &[f64; N], y: &[f64; N]) -> [f64; N] {
        std::array::from_fn(|i| threepg_core::real::libm_pow(x[i], y[i]))
    }
}

impl MathKernel for Vector {
    type F = f64;
    #[inline(always)]
    fn vectorized<B: Block>(block: B) -> B::Output {
        crate::kernels::with_isa(block)
    }
    #[inline]
    fn exp<const N: usize>(x: &[f64; N]) -> [f64; N] {
        crate::kernels::exp(x)
    }
    #[inline]
    fn ln<const N: usize>(x: &[f64; N]) -> [f64; N] {
        crate::kernels::ln(x)
    }
    #[inline]
    fn powf<const N: usize>(x: &[f64; N], y: &[f64; N]) -> [f64; N] {
        crate::kernels::pow(x, y)
    }
}

/// `f32` lanes widened to `f64` for a vector kernel, its results rounded back.
#[inline(always)]
fn widened<const N: usize>(x: &[f32; N]) -> [f64; N] {
    x.map(f64::from)
}

impl MathKernel for Single {
    type F = f32;
    #[inline(always)]
    fn vectorized<B: Block>(block: B) -> B::Output {
        crate::kernels::with_isa(block)
    }
    #[inline]
    fn exp<const N: usize>(x: &[f32; N]) -> [f32; N] {
        crate::kernels::exp_single(x)
    }
    #[inline]
    fn ln<const N: usize>(x: &[f32; N]) -> [f32; N] {
        crate::kernels::ln(&widened(x)).map(|v| v as f32)
    }
    #[inline]
    fn powf<const N: usize>(x: &[f32; N], y: &[f32; N]) -> [f32; N] {
        crate::kernels::pow_single(x, y)
    }
}

/// `N` values of the kernel's number (`f64`, or `f32` for [`Single`]), one per run; elementary
/// functions from the kernel `K`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub struct Lanes<const N: usize, K: MathKernel = Libm>(pub [K::F; N], pub PhantomData<K>);

/// `N` truth values: all bits set (true) or clear (false) per lane, as SIMD compares produce;
/// `B` is the bits of the lanes' number (`u64`, or `u32` for `f32`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(C, align(32))]
pub struct LaneMask<const N: usize, B = u64>(pub [B; N]);

/// The element type of `Lanes<N, K>`.
type F<K> = <K as MathKernel>::F;
/// The mask lane of `Lanes<N, K>`.
type B<K> = <F<K> as Float>::Bits;

impl<const N: usize, K: MathKernel> Lanes<N, K> {
    /// Lanes holding the values `x`.
    #[inline(always)]
    pub fn new(x: [K::F; N]) -> Self {
        Lanes(x, PhantomData)
    }
    /// Whether there are several lanes and every one holds lane 0's bits: the bits that differ
    /// from lane 0's, or-reduced (a few SIMD instructions; a fold of per-lane comparisons
    /// became scalar code).
    #[inline(always)]
    fn uniform(&self) -> bool {
        let first = self.0[0].to_bits();
        let mut differ = B::<K>::ZERO;
        for v in &self.0 {
            differ = differ | (v.to_bits() ^ first);
        }
        N > 1 && differ == B::<K>::ZERO
    }
    /// Lanes holding `f(i)` in lane `i` (rounded to the kernel's number).
    #[inline(always)]
    pub fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        Lanes::new(std::array::from_fn(|i| K::F::from_f64(f(i))))
    }
    #[inline(always)]
    fn map(self, f: impl Fn(F<K>) -> F<K>) -> Self {
        let mut r = self.0;
        for x in r.iter_mut() {
            *x = f(*x);
        }
        Lanes::new(r)
    }
    #[inline(always)]
    fn zip(self, o: Self, f: impl Fn(F<K>, F<K>) -> F<K>) -> Self {
        let mut r = self.0;
        for i in 0..N {
            r[i] = f(self.0[i], o.0[i]);
        }
        Lanes::new(r)
    }
    #[inline(always)]
    fn cmp(self, o: Self, f: impl Fn(F<K>, F<K>) -> bool) -> LaneMask<N, B<K>> {
        let mut m = [<B<K> as Bits>::ZERO; N];
        for i in 0..N {
            m[i] = if f(self.0[i], o.0[i]) { !<B<K> as Bits>::ZERO } else { <B<K> as Bits>::ZERO };
        }
        LaneMask(m)
    }
}

impl<const N: usize, B: Bits> LaneMask<N, B> {
    /// The truth value of lane `i`.
    #[inline(always)]
    pub fn lane(self, i: usize) -> bool {
        self.0[i] != B::ZERO
    }
}

impl<const N: usize, B: Bits> BitAnd for LaneMask<N, B> {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, o: Self) -> Self {
        let mut m = self.0;
        for i in 0..N {
            m[i] = m[i] & o.0[i];
        }
        LaneMask(m)
    }
}
impl<const N: usize, B: Bits> BitOr for LaneMask<N, B> {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, o: Self) -> Self {
        let mut m = self.0;
        for i in 0..N {
            m[i] = m[i] | o.0[i];
        }
        LaneMask(m)
    }
}
impl<const N: usize, B: Bits> Not for LaneMask<N, B> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        let mut m = self.0;
        for x in m.iter_mut() {
            *x = !*x;
        }
        LaneMask(m)
    }
}

impl<const N: usize, B: Bits> Mask for LaneMask<N, B> {
    #[inline(always)]
    fn splat(b: bool) -> Self {
        LaneMask([if b { !B::ZERO } else { B::ZERO }; N])
    }
    #[inline(always)]
    fn any(self) -> bool {
        self.0.iter().fold(B::ZERO, |a, &x| a | x) != B::ZERO
    }
    #[inline(always)]
    fn all(self) -> bool {
        self.0.iter().fold(!B::ZERO, |a, &x| a & x) != B::ZERO
    }
}

macro_rules! binop {
    ($Tr:ident, $f:ident, $TrA:ident, $fa:ident, $op:tt) => {
        impl<const N: usize, K: MathKernel> $Tr for Lanes<N, K> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                self.zip(o, |a, b| a $op b)
            }
        }
        impl<const N: usize, K: MathKernel> $TrA for Lanes<N, K> {
            #[inline(always)]
            fn $fa(&mut self, o: Self) {
                *self = self.zip(o, |a, b| a $op b);
            }
        }
    };
}
binop!(Add, add, AddAssign, add_assign, +);
binop!(Sub, sub, SubAssign, sub_assign, -);
impl<const N: usize, K: MathKernel> Mul for Lanes<N, K> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        self.zip(o, |a, b| a * b)
    }
}
impl<const N: usize, K: MathKernel> Div for Lanes<N, K> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        self.zip(o, |a, b| a / b)
    }
}
impl<const N: usize, K: MathKernel> Neg for Lanes<N, K> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|a| -a)
    }
}

impl<const N: usize, K: MathKernel> Real for Lanes<N, K> {
    type Mask = LaneMask<N, B<K>>;

    #[inline(always)]
    fn cst(x: f64) -> Self {
        Lanes::new([K::F::from_f64(x); N])
    }
    #[inline(always)]
    fn first(self) -> f64 {
        self.0[0].to_f64()
    }
    /// A value shared by every lane (a lane-invariant argument: the stand's age and climate in
    /// runs that differ only in other parameters) goes through the kernel once, on one lane.
    #[inline(always)]
    fn exp(self) -> Self {
        if self.uniform() {
            return Lanes::new([K::exp(&[self.0[0]])[0]; N]);
        }
        Lanes::new(K::exp(&self.0))
    }
    /// As [`Real::exp`], a value shared by every lane once.
    #[inline(always)]
    fn ln(self) -> Self {
        if self.uniform() {
            return Lanes::new([K::ln(&[self.0[0]])[0]; N]);
        }
        Lanes::new(K::ln(&self.0))
    }
    /// Exponents that are 0, 1 or NaN in every lane (parameters that switch a power law off,
    /// make it linear, or are not given: r3PG's missing allometries) skip the kernel with the
    /// C library's exact results, which both kernels also give lane by lane: `x^0 = 1`,
    /// `x^1 = x`, `1^NaN = 1` and `x^NaN = x + NaN` (a NaN) otherwise. A base and an exponent
    /// shared by every lane (the age curves and the temperature modifier of runs that differ
    /// only in other parameters) go through the kernel once, on one lane: the same bits, since
    /// a lane's result does not depend on the others.
    #[inline(always)]
    fn powf(self, e: Self) -> Self {
        if e.0.iter().all(|&y| y == K::F::ZERO) {
            return Self::cst(1.0);
        }
        if e.0.iter().all(|&y| y == K::F::ONE) {
            return self;
        }
        if e.0.iter().all(|y| y.is_nan()) {
            return self.zip(e, |x, y| if x == K::F::ONE { K::F::ONE } else { x + y });
        }
        if self.uniform() && e.uniform() {
            return Lanes::new([K::powf(&[self.0[0]], &[e.0[0]])[0]; N]);
        }
        Lanes::new(K::powf(&self.0, &e.0))
    }
    /// As the kernel `K` runs it ([`MathKernel::vectorized`]).
    #[inline(always)]
    fn vectorized<B: Block>(block: B) -> B::Output {
        K::vectorized(block)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(Float::sqrt)
    }
    #[inline]
    fn sin(self) -> Self {
        Lanes::new(K::map(&self.0, f64::sin))
    }
    #[inline]
    fn cos(self) -> Self {
        Lanes::new(K::map(&self.0, f64::cos))
    }
    #[inline]
    fn acos(self) -> Self {
        Lanes::new(K::map(&self.0, f64::acos))
    }
    #[inline]
    fn atan(self) -> Self {
        Lanes::new(K::map(&self.0, f64::atan))
    }
    // the f64 path's libmvec functions per lane, in every kernel
    #[inline]
    fn acos_vector_libm(self) -> Self {
        Lanes::new(K::map(&self.0, <f64 as Real>::acos_vector_libm))
    }
    #[inline]
    fn atan_vector_libm(self) -> Self {
        Lanes::new(K::map(&self.0, <f64 as Real>::atan_vector_libm))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        self.map(Float::abs)
    }
    #[inline(always)]
    fn trunc(self) -> Self {
        self.map(Float::trunc)
    }
    #[inline(always)]
    fn round(self) -> Self {
        self.map(Float::round)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> Self::Mask {
        self.cmp(o, |a, b| a < b)
    }
    #[inline(always)]
    fn le(self, o: Self) -> Self::Mask {
        self.cmp(o, |a, b| a <= b)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> Self::Mask {
        self.cmp(o, |a, b| a > b)
    }
    #[inline(always)]
    fn ge(self, o: Self) -> Self::Mask {
        self.cmp(o, |a, b| a >= b)
    }
    #[inline(always)]
    fn eq(self, o: Self) -> Self::Mask {
        self.cmp(o, |a, b| a == b)
    }
    #[inline(always)]
    fn ne(self, o: Self) -> Self::Mask {
        self.cmp(o, |a, b| a != b)
    }
    #[inline(always)]
    fn identical(self, o: Self) -> bool {
        self.0.iter().zip(&o.0).all(|(a, b)| a.to_bits() == b.to_bits())
    }
    #[inline(always)]
    fn select(m: Self::Mask, a: Self, b: Self) -> Self {
        let mut r = [K::F::ZERO; N];
        for i in 0..N {
            r[i] = K::F::from_bits((a.0[i].to_bits() & m.0[i]) | (b.0[i].to_bits() & !m.0[i]));
        }
        Lanes::new(r)
    }
}

/// A number type that holds a fixed number of runs side by side: `f64` (one) or [`Lanes<N>`]
/// (inputs go in and results come out as `f64`, whatever the lanes compute in).
pub trait Pack: Real + Send + Sync {
    /// Runs per value.
    const N: usize;
    /// The value whose lane `i` is `f(i)`.
    fn gather(f: impl FnMut(usize) -> f64) -> Self;
    /// Lane `i`.
    fn lane(self, i: usize) -> f64;
    /// Lane `i` of a mask.
    fn mask_lane(m: Self::Mask, i: usize) -> bool;
}

impl Pack for f64 {
    const N: usize = 1;
    #[inline(always)]
    fn gather(mut f: impl FnMut(usize) -> f64) -> Self {
        f(0)
    }
    #[inline(always)]
    fn lane(self, _i: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn mask_lane(m: bool, _i: usize) -> bool {
        m
    }
}

impl<const N: usize, K: MathKernel> Pack for Lanes<N, K> {
    const N: usize = N;
    #[inline(always)]
    fn gather(f: impl FnMut(usize) -> f64) -> Self {
        Lanes::from_fn(f)
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        self.0[i].to_f64()
    }
    #[inline(always)]
    fn mask_lane(m: Self::Mask, i: usize) -> bool {
        m.lane(i)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn select_takes_lanes_bitwise_and_discards_nan() {
        let a = Lanes::<4>::new([1.0, f64::NAN, -0.0, 4.0]);
        let b = Lanes::<4>::new([f64::NAN, 2.0, 3.0, f64::INFINITY]);
        let m = LaneMask([!0, 0, !0, 0]);
        let r = <Lanes<4> as Real>::select(m, a, b);
        assert_eq!(r.0[0], 1.0);
        assert_eq!(r.0[1], 2.0);
        assert_eq!(r.0[2].to_bits(), (-0.0f64).to_bits());
        assert_eq!(r.0[3], f64::INFINITY);
    }

    #[test]
    fn masks_and_comparisons() {
        let a = Lanes::<4>::new([1.0, 2.0, f64::NAN, 4.0]);
        let b = Lanes::<4>::cst(2.0);
        let lt = a.lt(b);
        assert_eq!([lt.lane(0), lt.lane(1), lt.lane(2), lt.lane(3)], [true, false, false, false]);
        assert!(lt.any() && !lt.all());
        assert!((!LaneMask::<4>::splat(false)).all());
        let ne = a.ne(a); // NaN != NaN
        assert!(ne.lane(2) && !ne.lane(0));
    }

    #[test]
    fn lanes_equal_the_scalar_functions_bitwise() {
        let xs = [0.3, 1.7, 1e-8, 123.456, 0.999999, 2.5, -2.5, 7.0];
        let a = Lanes::<8>::new(xs);
        let e = Lanes::<8>::new(xs.map(|x| x * 0.37 - 0.1));
        for i in 0..8 {
            let x = xs[i];
            assert_eq!(a.exp().0[i].to_bits(), x.exp().to_bits());
            assert_eq!(a.abs().ln().0[i].to_bits(), x.abs().ln().to_bits());
            assert_eq!(a.abs().powf(e).0[i].to_bits(), x.abs().powf(e.0[i]).to_bits());
            assert_eq!(a.abs().sqrt().0[i].to_bits(), x.abs().sqrt().to_bits());
            assert_eq!(Real::round(a).0[i], Real::round(x));
            assert_eq!((a / e - a * e).0[i].to_bits(), (x / e.0[i] - x * e.0[i]).to_bits());
        }
    }

    /// A value shared by all lanes takes the one-lane shortcut of `exp`, `ln` and `powf`; its
    /// result must be what the kernel gives that value among different ones in a full vector.
    fn shared_values_take_the_kernels_bits<K: MathKernel>() {
        let f = K::F::from_f64;
        let values = [0.0, -0.0, 1.0, 0.37, 2.5, 1e-300, 123.456, 800.0, -3.0, f64::NAN, f64::INFINITY];
        let exponents = [0.0, 1.0, 0.5, -1.7, 2.0 / 3.0, 24.0 / 7.5, 700.0, f64::NAN];
        let same = |a: K::F, b: K::F| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
        for &x in &values {
            // x in lane 5 of a vector of other values: the kernel's full-vector path
            let mixed =
                Lanes::<16, K>::new(std::array::from_fn(|i| if i == 5 { f(x) } else { f(0.1 * i as f64 + 0.05) }));
            let shared = Lanes::<16, K>::new([f(x); 16]);
            assert!(shared.uniform() && !mixed.uniform());
            assert!(shared.exp().0.iter().all(|&v| same(v, mixed.exp().0[5])), "exp({x})");
            assert!(shared.ln().0.iter().all(|&v| same(v, mixed.ln().0[5])), "ln({x})");
            for &y in &exponents {
                let mixed_y =
                    Lanes::<16, K>::new(std::array::from_fn(|i| if i == 5 { f(y) } else { f(1.5 - 0.2 * i as f64) }));
                let power = shared.powf(Lanes::new([f(y); 16]));
                assert!(power.0.iter().all(|&v| same(v, mixed.powf(mixed_y).0[5])), "{x}^{y}");
            }
        }
    }

    #[test]
    fn shared_values_go_through_the_kernel_once_with_its_bits() {
        shared_values_take_the_kernels_bits::<Libm>();
        shared_values_take_the_kernels_bits::<Vector>();
        shared_values_take_the_kernels_bits::<Single>();
    }
}
