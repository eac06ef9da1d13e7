//! The number type the model computes with.
//!
//! The model is written once, against [`Real`]. The same code then runs on plain `f64` (one run),
//! on SIMD vectors (many runs in lockstep, one per lane), and on dual numbers or tape variables
//! (gradients). Every value-dependent branch of the model goes through the comparison and
//! selection operations of this trait ([`Real::lt`], [`Real::select`], [`Mask::any`], ...), never
//! through arithmetic masking (`m*a + (1-m)*b`): in 3-PG the branch not taken is often NaN or Inf.

use std::fmt::Debug;
use std::ops::{Add, AddAssign, BitAnd, BitOr, Div, Mul, Neg, Not, Sub, SubAssign};

/// A lane-wise boolean: the result of comparing two [`Real`] values.
///
/// For `f64` it is `bool`; for a SIMD vector it holds one truth value per lane.
pub trait Mask: Copy + Debug + BitAnd<Output = Self> + BitOr<Output = Self> + Not<Output = Self> {
    /// The same truth value in every lane.
    fn splat(b: bool) -> Self;
    /// True if any lane is true (used to skip a block that no lane needs).
    fn any(self) -> bool;
    /// True if every lane is true.
    fn all(self) -> bool;
}

impl Mask for bool {
    #[inline(always)]
    fn splat(b: bool) -> Self {
        b
    }
    #[inline(always)]
    fn any(self) -> bool {
        self
    }
    #[inline(always)]
    fn all(self) -> bool {
        self
    }
}

/// The numbers of the model: IEEE semantics, lane-wise; double precision but for the float32
/// lanes of `threepg-batch` (`--precision single`).
///
/// The elementary functions must follow the C library's `exp`, `log`, `pow`, ... closely, because
/// r3PG (gfortran) calls them; the `f64` implementation calls exactly those.
pub trait Real:
    Copy
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + 'static
{
    /// The mask produced by comparisons.
    type Mask: Mask;

    /// A constant, the same in every lane.
    fn cst(x: f64) -> Self;
    /// The value of the first lane, without derivatives (for diagnostics and integer logic that
    /// is known to be lane-invariant).
    fn first(self) -> f64;

    /// Natural exponential.
    fn exp(self) -> Self;
    /// Natural logarithm.
    fn ln(self) -> Self;
    /// `self ** e` as a C library `pow` call.
    fn powf(self, e: Self) -> Self;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Sine (radians).
    fn sin(self) -> Self;
    /// Cosine (radians).
    fn cos(self) -> Self;
    /// Arc cosine (radians).
    fn acos(self) -> Self;
    /// Arc tangent (radians).
    fn atan(self) -> Self;
    /// acos as glibc's vector math library (libmvec) computes it. gfortran vectorises r3PG's
    /// 12-month solar tables and calls libmvec there; using the same function makes the day
    /// lengths bitwise equal to r3PG's. Same value as [`Real::acos`] to within an ulp or two
    /// (and the same derivative).
    fn acos_vector_libm(self) -> Self {
        self.acos()
    }
    /// atan as glibc's vector math library computes it (see [`Real::acos_vector_libm`]).
    fn atan_vector_libm(self) -> Self {
        self.atan()
    }
    /// Absolute value.
    fn abs(self) -> Self;
    /// Truncation toward zero, Fortran `int()` (piecewise constant: zero derivative).
    fn trunc(self) -> Self;
    /// Rounding half away from zero, Fortran `NINT()` (piecewise constant: zero derivative).
    fn round(self) -> Self;

    /// Lane-wise `self < o`.
    fn lt(self, o: Self) -> Self::Mask;
    /// Lane-wise `self <= o`.
    fn le(self, o: Self) -> Self::Mask;
    /// Lane-wise `self > o`.
    fn gt(self, o: Self) -> Self::Mask;
    /// Lane-wise `self >= o`.
    fn ge(self, o: Self) -> Self::Mask;
    /// Lane-wise `self == o`.
    fn eq(self, o: Self) -> Self::Mask;
    /// Lane-wise `self != o`.
    fn ne(self, o: Self) -> Self::Mask;
    /// Lane-wise `if m { a } else { b }`. The lanes of the branch not taken are discarded
    /// whatever they hold (NaN, Inf).
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;

    /// Lane-wise `if m { a() } else { b() }`, evaluating a branch only when some lane takes it
    /// (Fortran's `if`/`where` skip the work too). Same result as [`Real::select`].
    ///
    /// The model's callers mark both closures `#[inline(always)]`: a closure left as a function
    /// of its own (as LLVM leaves a large one called from several places) is compiled for the
    /// baseline instruction set, not for the caller's of [`Real::vectorized`], and its lanes
    /// then run on SSE2.
    #[inline(always)]
    fn select_with(m: Self::Mask, a: impl FnOnce() -> Self, b: impl FnOnce() -> Self) -> Self {
        if m.all() {
            a()
        } else if !m.any() {
            b()
        } else {
            Self::select(m, a(), b())
        }
    }

    /// Whether `self` and `o` are the same number in every lane, bit for bit, with the same
    /// derivatives: then any function of them has the same result, and a cached one can be
    /// reused (see [`PowCache`]). The default, `false`, never reuses.
    #[inline(always)]
    fn identical(self, _o: Self) -> bool {
        false
    }

    /// Runs `block`, a hot part of the model, compiled for the
    /// widest SIMD instructions of the CPU where the number type holds many runs (see
    /// `threepg-batch`); the default just calls it. The results are the same: the model's
    /// arithmetic is IEEE-exact on every instruction set.
    #[inline(always)]
    fn vectorized<B: Block>(block: B) -> B::Output {
        block.run()
    }

    /// `x * x`: what gfortran emits for `x ** 2.d0`.
    #[inline(always)]
    fn sq(self) -> Self {
        self * self
    }
    /// Fortran `min(a, b)` for non-NaN operands: `b` where `b < a`, else `a`.
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        Self::select(o.lt(self), o, self)
    }
    /// Fortran `max(a, b)` for non-NaN operands: `b` where `b > a`, else `a`.
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Self::select(o.gt(self), o, self)
    }
    /// `self` where `m`, else zero (Fortran `where (.not. m) x = 0`).
    #[inline(always)]
    fn or_zero(self, m: Self::Mask) -> Self {
        Self::select(m, self, Self::cst(0.0))
    }
    /// `self` with the lanes of `m` replaced by `v` (Fortran `where (m) x = v`).
    #[inline(always)]
    fn set_where(self, m: Self::Mask, v: Self) -> Self {
        Self::select(m, v, self)
    }
}

impl Real for f64 {
    type Mask = bool;

    #[inline(always)]
    fn identical(self, o: Self) -> bool {
        self.to_bits() == o.to_bits()
    }

    #[inline(always)]
    fn cst(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn first(self) -> f64 {
        self
    }
    #[inline(always)]
    fn exp(self) -> Self {
        f64::exp(self)
    }
    #[inline(always)]
    fn ln(self) -> Self {
        f64::ln(self)
    }
    /// The C library's `pow`; for the exponents 1 and 0 its result is known exactly (`x`, and 1
    /// even for NaN), so the call is skipped.
    #[inline(always)]
    fn powf(self, e: Self) -> Self {
        if e == 1.0 {
            self
        } else if e == 0.0 {
            1.0
        } else {
            libm_pow(self, e)
        }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn sin(self) -> Self {
        f64::sin(self)
    }
    #[inline(always)]
    fn cos(self) -> Self {
        f64::cos(self)
    }
    #[inline(always)]
    fn acos(self) -> Self {
        f64::acos(self)
    }
    #[inline(always)]
    fn atan(self) -> Self {
        f64::atan(self)
    }
    fn acos_vector_libm(self) -> Self {
        libm_vector::acos(self)
    }
    fn atan_vector_libm(self) -> Self {
        libm_vector::atan(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn trunc(self) -> Self {
        f64::trunc(self)
    }
    #[inline(always)]
    fn round(self) -> Self {
        f64::round(self)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> bool {
        self < o
    }
    #[inline(always)]
    fn le(self, o: Self) -> bool {
        self <= o
    }
    #[inline(always)]
    fn gt(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn ge(self, o: Self) -> bool {
        self >= o
    }
    #[inline(always)]
    fn eq(self, o: Self) -> bool {
        self == o
    }
    #[inline(always)]
    fn ne(self, o: Self) -> bool {
        self != o
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m {
            a
        } else {
            b
        }
    }
}

/// The last results of `pow` at a few call sites. r3PG calls its size routine twice in a row
/// (and again after each mortality event), and the second call often repeats the first one's
/// powers exactly; [`PowCache::pow`] then returns the remembered result, which is bitwise what
/// the call would return.
///
/// Bases, exponents and results are kept in separate arrays, so that a hit compares and
/// returns values in place and a miss stores three plain values (for wide lane types these
/// copies cost as much as the arithmetic).
#[derive(Debug, Clone, Copy)]
pub struct PowCache<R, const N: usize> {
    known: [bool; N],
    base: [R; N],
    exp: [R; N],
    value: [R; N],
}

impl<R: Real, const N: usize> Default for PowCache<R, N> {
    fn default() -> Self {
        let zero = [R::cst(0.0); N];
        PowCache { known: [false; N], base: zero, exp: zero, value: zero }
    }
}

impl<R: Real, const N: usize> PowCache<R, N> {
    /// `base.powf(e)`, remembered at call site `site` (0..N).
    #[inline(always)]
    pub fn pow(&mut self, site: usize, base: R, e: R) -> R {
        if self.known[site] && self.base[site].identical(base) && self.exp[site].identical(e) {
            return self.value[site];
        }
        let v = base.powf(e);
        self.known[site] = true;
        self.base[site] = base;
        self.exp[site] = e;
        self.value[site] = v;
        v
    }
}

/// A hot part of the model for [`Real::vectorized`]: `run` and what it calls are
/// `#[inline(always)]`, so that all of it is compiled into the caller's instruction set.
pub trait Block {
    /// What the block returns.
    type Output;
    /// Runs the block.
    fn run(self) -> Self::Output;
}

/// The C library's `pow`, with arguments the optimiser cannot see. Where inlining shows LLVM a
/// constant operand it rewrites `pow` calls (`pow(x, 0.5)` as `sqrt(x)`, `pow(2, x)` as
/// `exp2(x)`), which differ from `pow` in the last bit now and then, so that the same model
/// code would give different bits depending on what the compiler inlined. r3PG calls `pow`,
/// and so does every number type here, wherever it is inlined.
#[inline(always)]
pub fn libm_pow(x: f64, y: f64) -> f64 {
    extern "C" {
        fn pow(x: f64, y: f64) -> f64;
    }
    let (x, y) = std::hint::black_box((x, y));
    // SAFETY: C99 `pow` of the platform's C library: a function of two doubles
    unsafe { pow(x, y) }
}

/// glibc's libmvec where the build found it (see `build.rs`), else the scalar C library.
mod libm_vector {
    #[cfg(threepg_libmvec)]
    extern "C" {
        fn threepg_libmvec_acos(x: f64) -> f64;
        fn threepg_libmvec_atan(x: f64) -> f64;
    }

    #[cfg(threepg_libmvec)]
    pub fn acos(x: f64) -> f64 {
        // SAFETY: a pure function of one double, defined in csrc/libmvec_shim.c
        unsafe { threepg_libmvec_acos(x) }
    }

    #[cfg(threepg_libmvec)]
    pub fn atan(x: f64) -> f64 {
        // SAFETY: as above
        unsafe { threepg_libmvec_atan(x) }
    }

    #[cfg(not(threepg_libmvec))]
    pub fn acos(x: f64) -> f64 {
        x.acos()
    }

    #[cfg(not(threepg_libmvec))]
    pub fn atan(x: f64) -> f64 {
        x.atan()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn select_discards_nan_branch() {
        let nan = f64::NAN;
        assert_eq!(<f64 as Real>::select(true, 1.0, nan), 1.0);
        assert_eq!(2.0_f64.or_zero(false), 0.0);
        assert_eq!(Real::min(3.0_f64, 2.0), 2.0);
        assert_eq!(Real::max(3.0_f64, 2.0), 3.0);
        assert_eq!(<f64 as Real>::select_with(false, || unreachable!(), || 4.0), 4.0);
    }

    #[test]
    fn vector_libm_agrees_with_scalar_libm_to_an_ulp() {
        for i in 0..2000 {
            let x = -1.0 + i as f64 / 1000.0;
            let (a, b) = (x.acos_vector_libm(), x.acos());
            assert!((a - b).abs() <= 4.0 * f64::EPSILON * b.abs().max(1e-300), "acos({x}): {a} vs {b}");
            let y = (x * 50.0).atan_vector_libm();
            assert!((y - (x * 50.0).atan()).abs() <= 4.0 * f64::EPSILON, "atan");
        }
        assert!(f64::NAN.acos_vector_libm().is_nan());
        assert!(2.0_f64.acos_vector_libm().is_nan());
    }

    #[test]
    fn pow_shortcuts_are_what_the_c_library_returns() {
        let mut x = 0x9E37_79B9_7F4A_7C15_u64;
        for _ in 0..1_000_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let v = f64::from_bits(x);
            for e in [0.0, 1.0] {
                let (ours, libm) = (Real::powf(v, e), f64::powf(v, e));
                assert!(ours.to_bits() == libm.to_bits() || (ours.is_nan() && libm.is_nan()), "pow({v:e}, {e})");
            }
        }
    }

    #[test]
    fn pow_cache_returns_what_pow_returns() {
        let mut c = PowCache::<f64, 2>::default();
        assert_eq!(c.pow(0, 2.0, 0.5), 2f64.powf(0.5));
        assert_eq!(c.pow(0, 2.0, 0.5), 2f64.powf(0.5));
        assert_eq!(c.pow(0, 3.0, 0.5), 3f64.powf(0.5));
        assert_eq!(c.pow(1, f64::NAN, 0.0), 1.0);
        assert!(c.pow(1, 0.0, f64::NAN).is_nan());
        assert!(!(-0.0f64).identical(0.0));
    }

    #[test]
    fn nint_rounds_half_away_from_zero() {
        assert_eq!(Real::round(2.5_f64), 3.0);
        assert_eq!(Real::round(-2.5_f64), -3.0);
        assert_eq!(Real::trunc(-2.7_f64), -2.0);
    }
}
