//! Vector kernels for `exp`, `ln` and `pow` over `[f64; N]`: glibc's algorithms, bit for bit.
//!
//! glibc (since 2.28) computes `exp`, `log` and `pow` with table-driven algorithms from Arm's
//! optimized-routines (Szabolcs Nagy): `sysdeps/ieee754/dbl-64/e_exp.c`, `e_log.c`, `e_pow.c`.
//! On x86-64 CPUs with AVX2 and FMA it runs them compiled with `-mfma -mavx2`
//! (`__ieee754_exp_fma`, `__ieee754_log_fma`, `__ieee754_pow_fma`), where GCC has fused
//! every product whose only use is a sum into one FMA. Each function here is that compiled
//! code's main path operation for operation (the same tables, [`glibc_tables`], the same
//! coefficients, the same FMAs in the same places, read off the instructions of glibc 2.36's
//! `libm.so.6`), written as straight-line `f64` code on one lane (`mul_add`, integer
//! manipulation of the bits, no branches) and applied to every lane by a loop that LLVM
//! vectorises. Every operation is a correctly rounded IEEE operation, so a lane computes the
//! bits glibc's scalar function computes, whatever the width of the array, the lane and the
//! instruction-set variant (AVX2 + FMA or AVX-512, picked at run time).
//!
//! The main paths, and the arguments they take (all others, rare in the model, are computed
//! by the C library lane by lane after the vector pass, so special values, overflow,
//! underflow and subnormal results are glibc's too; only `pow`'s `x^±0 = 1`, `1^y = 1` and
//! `+0^y = +0` for `y > 0`, which the model meets often, are glibc's exact answers selected in
//! the vector pass):
//!
//! * `exp`: `x = (128·m + j)·ln2/128 + r` (`k` by one FMA with the 1.5·2^52 shift, the
//!   two-part `ln 2/128`), `e^x = 2^m · 2^(j/128) · (1 + tail_j + r + C2 r² + … + C5 r⁵)`, the
//!   scale's exponent added to the table's bits; for `2^-54 ≤ |x| < 512`.
//! * `ln`: `x = 2^k · z`, `z ∈ [0.6875, 1.375)` in one of 128 subintervals with a tabulated
//!   `1/c` (so `r = z/c − 1` is one exact FMA) and `ln c`; `ln x = k ln2 + ln c + r + A0 r² + …
//!   + A4 r⁶` summed as head and tail; near 1 (`x ∈ [1 − 2^-4, 1 + 0x1.09p-4)`) a degree-12
//!   polynomial in `x − 1` with the leading terms split exactly; for positive normal `x`.
//! * `pow`: `ln x` as above but with its own table (`ln c` with a tail) and a degree-8
//!   polynomial, in double-double (≈ 2^-68 relative); `y · ln x` as a double-double by one FMA;
//!   `exp` of it as above with the tail added to `r`; for positive normal `x`,
//!   `2^-65 ≤ |y| < 2^63` and `2^-54 ≤ |y ln x| < 512`.
//!
//! The tests compare every kernel with the C library bit for bit over millions of arguments
//! in every range and all special values. On a CPU without AVX2 and FMA glibc runs these
//! algorithms compiled without FMA (other roundings); the portable variant therefore calls
//! the C library lane by lane, as [`crate::Libm`] does. [`agrees_with_libm`] tells whether the
//! vector kernels compute this machine's C library's bits (glibc ≥ 2.28 on x86-64), checked
//! once per process.
//!
//! [`pow_single`] is `pow` for the float32 lanes of [`crate::Single`]: `e^(y ln x)` in double,
//! rounded to `f32` (not glibc's `powf`, but the rounded power of the widened arguments, tested
//! against the C library's `pow` rounded), from a `ln` and an `exp` of its own without tables
//! (a float32 result needs about 10⁻¹⁴ of them, not glibc's last bit, and table gathers cost
//! more than the longer polynomials). [`exp_single`] is that `exp`, rounded, for the same lanes.
//!
//! `sin`, `cos`, `acos`, `atan` have no vector kernel (the model calls them a few times per
//! month, not per cohort); [`crate::Vector`] calls the C library per lane for those, which is
//! still one kernel for every lane.

#![allow(clippy::needless_range_loop)] // indexed lane loops are what LLVM vectorises best

mod glibc_tables;

use glibc_tables::{EXP_CONST, EXP_TAB, LOG_CONST, LOG_TAB, POW_CONST, POW_TAB};
use std::cell::Cell;
use std::sync::OnceLock;
use threepg_core::real::{libm_pow, Block};

/// Table entry `i` of `t` as a double.
#[inline(always)]
fn at(t: &[u64], i: usize) -> f64 {
    f64::from_bits(t[i])
}

/// `a · b + c` with one rounding: the FMA instruction inside the AVX2 + FMA and AVX-512
/// variants (`#[target_feature]`), where glibc's FMA build has one.
#[inline(always)]
fn fma(a: f64, b: f64, c: f64) -> f64 {
    a.mul_add(b, c)
}

/// The top 12 bits of `x` (sign and exponent).
#[inline(always)]
fn top12(x: f64) -> u64 {
    x.to_bits() >> 52
}

/// `k` as a double, for `|k| < 2^51` (exact; no 64-bit integer conversion needed).
#[inline(always)]
fn int_to_f64(k: i64) -> f64 {
    const SHIFT: f64 = 6755399441055744.0; // 1.5 · 2^52
    f64::from_bits(SHIFT.to_bits().wrapping_add(k as u64)) - SHIFT
}

/// The end of glibc's `exp` and `pow`: `e^(kd·ln2/128 + r)` from `ki` (the bits of
/// `x·128/ln 2 + 1.5·2^52`) and the reduced `r`, for results whose scale is normal.
#[inline(always)]
fn exp_finish(r: f64, ki: u64) -> f64 {
    let j = 2 * (ki % 128) as usize;
    let top = ki << 45;
    let tail = at(&EXP_TAB, j);
    let scale = f64::from_bits(EXP_TAB[j + 1].wrapping_add(top));
    let r2 = r * r;
    let a = fma(fma(r, at(&EXP_CONST, 4), at(&EXP_CONST, 3)), r2, tail + r);
    let tmp = fma(fma(r, at(&EXP_CONST, 6), at(&EXP_CONST, 5)), r2 * r2, a);
    fma(tmp, scale, scale)
}

/// `kd` (the nearest multiple of ln 2/128 to `x`, in units of it) and the bits `ki` of the
/// shifted value, and `x − kd·ln2/128` in two FMAs.
#[inline(always)]
fn exp_reduce(x: f64) -> (u64, f64) {
    let shift = at(&EXP_CONST, 7);
    let kd = fma(x, at(&EXP_CONST, 0), shift);
    let ki = kd.to_bits();
    let kd = kd - shift;
    (ki, fma(kd, at(&EXP_CONST, 2), fma(kd, at(&EXP_CONST, 1), x)))
}

/// glibc's main path of `exp` applies: `2^-54 ≤ |x| < 512` (the top bits of `|x|` in
/// `[0x3c9, 0x407]`).
#[inline(always)]
fn exp_main(x: f64) -> bool {
    (top12(x) & 0x7ff).wrapping_sub(0x3c9) <= 0x3e
}

/// `e^x` on glibc's main path (other arguments give unspecified values).
#[inline(always)]
fn exp_core(x: f64) -> f64 {
    let (ki, r) = exp_reduce(x);
    exp_finish(r, ki)
}

/// glibc's main path of `log` applies: `x` positive and normal (the top 16 bits in
/// `[0x0010, 0x7fef]`).
#[inline(always)]
fn ln_main(x: f64) -> bool {
    (x.to_bits() >> 48).wrapping_sub(0x0010) < 0x7ff0 - 0x0010
}

/// `x` is in glibc's interval near 1 for `log`, `[1 − 2^-4, 1 + 0x1.09p-4)`.
#[inline(always)]
fn ln_is_near_1(x: f64) -> bool {
    const LO: u64 = 0x3fee000000000000; // 1 − 2^-4
    const HI: u64 = 0x3ff1090000000000; // 1 + 0x1.09p-4
    x.to_bits().wrapping_sub(LO) < HI - LO
}

/// `ln x` for `x` near 1 ([`ln_is_near_1`]): with `r = x − 1`, `r + B0 r² + r³ (B1 + … +
/// B10 r⁹)`, `B0 r²` from `r` split exactly.
#[inline(always)]
fn ln_near_1(x: f64) -> f64 {
    let c = |i| at(&LOG_CONST, i);
    let r = x - 1.0;
    let r2 = r * r;
    let r3 = r * r2;
    let pa = fma(r2, c(10), fma(r, c(9), c(8)));
    let pb = fma(r2, c(13), fma(r, c(12), c(11)));
    let pc = fma(r3, c(17), fma(r2, c(16), fma(r, c(15), c(14))));
    let p = fma(fma(pc, r3, pb), r3, pa);
    const TWO27: f64 = 134217728.0;
    let rhi = fma(-TWO27, r, fma(r, TWO27, r));
    let rlo = r - rhi;
    let rhi2 = rhi * rhi;
    let hi = fma(rhi2, c(7), r);
    let lo = fma(rhi2, c(7), r - hi);
    let lo = fma(c(7) * rlo, r + rhi, lo);
    hi + fma(p, r3, lo)
}

/// `ln x` for positive normal `x` away from 1: `x = 2^k z`, `z ∈ [OFF, 2·OFF)` in subinterval
/// `i`, `ln x = k ln2 + ln c + ln(1 + r)`.
#[inline(always)]
fn ln_far(x: f64) -> f64 {
    let c = |i| at(&LOG_CONST, i);
    let ix = x.to_bits();
    let tmp = ix.wrapping_sub(0x3fe6000000000000);
    let i = ((tmp >> 45) % 128) as usize;
    let k = (tmp as i64) >> 52;
    let z = f64::from_bits(ix.wrapping_sub(tmp & (0xfff << 52)));
    let kd = int_to_f64(k);
    let r = fma(z, at(&LOG_TAB, 2 * i), -1.0);
    let w = fma(kd, c(0), at(&LOG_TAB, 2 * i + 1));
    let hi = r + w;
    let lo = fma(kd, c(1), w - hi + r);
    let r2 = r * r;
    let q = fma(fma(r, c(6), c(5)), r2, fma(r, c(4), c(3)));
    fma(r * r2, q, fma(r2, c(2), lo)) + hi
}

/// `ln x` on glibc's main path (other arguments give unspecified values).
#[inline(always)]
fn ln_core(x: f64) -> f64 {
    if ln_is_near_1(x) {
        ln_near_1(x)
    } else {
        ln_far(x)
    }
}

/// `ln x` in double-double as glibc's `pow` computes it (its `log_inline`), for positive
/// normal `x`: `(hi, tail)`, relative error ≈ 2^-68.
#[inline(always)]
fn pow_ln(x: f64) -> (f64, f64) {
    const OFF: u64 = 0x3fe6955500000000;
    let c = |i| at(&POW_CONST, i);
    let ix = x.to_bits();
    let tmp = ix.wrapping_sub(OFF);
    let i = ((tmp >> 45) % 128) as usize;
    let k = (tmp as i64) >> 52;
    let z = f64::from_bits(ix.wrapping_sub(tmp & (0xfff << 52)));
    let kd = int_to_f64(k);
    let t1 = fma(kd, c(0), at(&POW_TAB, 3 * i + 1));
    let lo1 = fma(kd, c(1), at(&POW_TAB, 3 * i + 2));
    let r = fma(z, at(&POW_TAB, 3 * i), -1.0); // exact
    let ar = r * c(2); // A0 = −1/2
    let t2 = r + t1;
    let ar2 = r * ar;
    let lo2 = t1 - t2 + r;
    let ar3 = r * ar2;
    let lo3 = fma(ar, r, -ar2);
    let hi = t2 + ar2;
    let lo4 = t2 - hi + ar2;
    let q = fma(ar2, fma(fma(r, c(8), c(7)), ar2, fma(r, c(6), c(5))), fma(r, c(4), c(3)));
    let lo = fma(ar3, q, lo1 + lo2 + lo3 + lo4);
    let y = hi + lo;
    (y, hi - y + lo)
}

/// `x^y` on glibc's main path, and whether it applies: positive normal `x`,
/// `2^-65 ≤ |y| < 2^63`, `2^-54 ≤ |y ln x| < 512` (other arguments give unspecified values).
#[inline(always)]
fn pow_core(x: f64, y: f64) -> (f64, bool) {
    let (hi, lo) = pow_ln(x);
    let ehi = y * hi;
    let elo = fma(y, lo, fma(hi, y, -ehi));
    let (ki, r) = exp_reduce(ehi);
    let main = top12(x).wrapping_sub(1) < 0x7fe && (top12(y) & 0x7ff).wrapping_sub(0x3be) < 0x80 && exp_main(ehi);
    (exp_finish(elo + r, ki), main)
}

/// `e^x` on one lane: glibc's bits.
#[inline(always)]
pub fn exp_1(x: f64) -> f64 {
    if exp_main(x) {
        exp_core(x)
    } else {
        x.exp()
    }
}

/// `ln x` on one lane: glibc's bits.
#[inline(always)]
pub fn ln_1(x: f64) -> f64 {
    if ln_main(x) {
        ln_core(x)
    } else {
        x.ln()
    }
}

/// `x^y` on one lane: glibc's bits.
#[inline(always)]
pub fn pow_1(x: f64, y: f64) -> f64 {
    pow_n(&[x], &[y])[0]
}

// The lane loops: the main path on every lane (vectorised, no branches), then the C library
// for the lanes outside it, if any.

#[inline(always)]
fn exp_n<const N: usize>(x: &[f64; N]) -> [f64; N] {
    let mut r = [0.0; N];
    let mut all = true;
    for i in 0..N {
        r[i] = exp_core(x[i]);
        all &= exp_main(x[i]);
    }
    if !all {
        for i in 0..N {
            if !exp_main(x[i]) {
                r[i] = x[i].exp();
            }
        }
    }
    r
}

#[inline(always)]
fn ln_n<const N: usize>(x: &[f64; N]) -> [f64; N] {
    let mut r = [0.0; N];
    let (mut all, mut near) = (true, false);
    for i in 0..N {
        r[i] = ln_far(x[i]);
        all &= ln_main(x[i]);
        near |= ln_is_near_1(x[i]);
    }
    if near {
        for i in 0..N {
            if ln_is_near_1(x[i]) {
                r[i] = ln_near_1(x[i]);
            }
        }
    }
    if !all {
        for i in 0..N {
            if !ln_main(x[i]) {
                r[i] = x[i].ln();
            }
        }
    }
    r
}

/// glibc's exact answers off its `pow`'s main path that the model meets often (a fertility of
/// 1, a zero stock): `x^±0 = 1` and `1^y = 1` for every `x` and `y`, NaN included, and `+0^y =
/// +0` for `y > 0`; else `v`. With whether one of them applies.
#[inline(always)]
fn pow_exact(x: f64, y: f64, v: f64) -> (f64, bool) {
    let one = (y == 0.0) | (x == 1.0);
    let zero = (x.to_bits() == 0) & (y > 0.0);
    (
        if one {
            1.0
        } else if zero {
            0.0
        } else {
            v
        },
        one | zero,
    )
}

#[inline(always)]
fn pow_n<const N: usize>(x: &[f64; N], y: &[f64; N]) -> [f64; N] {
    let mut r = [0.0; N];
    let mut main = [true; N];
    let mut all = true;
    for i in 0..N {
        let (v, on_path) = pow_core(x[i], y[i]);
        let (v, exact) = pow_exact(x[i], y[i], v);
        r[i] = v;
        main[i] = on_path | exact;
        all &= main[i];
    }
    if !all {
        for i in 0..N {
            if !main[i] {
                r[i] = libm_pow(x[i], y[i]);
            }
        }
    }
    r
}

// The portable variant: the C library lane by lane (glibc's build without FMA rounds
// differently from the FMA code above).

#[inline(always)]
fn exp_libm<const N: usize>(x: &[f64; N]) -> [f64; N] {
    x.map(f64::exp)
}

#[inline(always)]
fn ln_libm<const N: usize>(x: &[f64; N]) -> [f64; N] {
    x.map(f64::ln)
}

#[inline(always)]
fn pow_libm<const N: usize>(x: &[f64; N], y: &[f64; N]) -> [f64; N] {
    std::array::from_fn(|i| libm_pow(x[i], y[i]))
}

#[inline(always)]
fn exp_single_libm<const N: usize>(x: &[f32; N]) -> [f32; N] {
    x.map(|v| f64::from(v).exp() as f32)
}

#[inline(always)]
fn pow_single_libm<const N: usize>(x: &[f32; N], y: &[f32; N]) -> [f32; N] {
    std::array::from_fn(|i| libm_pow(x[i].into(), y[i].into()) as f32)
}

/// `ln 2` in two parts: `LN2_HI` ends in 11 zero bits, so `k · LN2_HI` is exact for `|k| < 2^11`.
/// (fdlibm's `ln2_hi` and `ln2_lo`: bits `0x3fe62e42fee00000` and `0x3dea39ef35793c76`.)
const LN2_HI: f64 = 6.931_471_803_691_238e-1;
const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;

/// `ln x` for a positive normal double `x` (every positive `f32` widened is one), without tables:
/// `x = 2^k m` with `m ∈ [√½, √2)`, `s = (m − 1)/(m + 1)` (`|s| ≤ 0.1716`; `m − 1` exact),
/// `ln m = 2 atanh s = 2 (s + s³/3 + … + s¹⁷/17)` (Abramowitz & Stegun 4.1.28; truncation below
/// `2 s¹⁹/19 < 3·10⁻¹⁶`), `ln x = k ln 2 + ln m` with the two-part `ln 2`. Absolute error about
/// `2^-52 max(|ln x|, 1)`: what the power of [`pow_single_n`] needs, which depends on the absolute
/// error of `y ln x`.
#[inline(always)]
fn ln_table_free(x: f64) -> f64 {
    const SQRT_HALF: u64 = 0x3fe6a09e667f3bcd;
    const C: [f64; 8] = [2.0 / 3.0, 2.0 / 5.0, 2.0 / 7.0, 2.0 / 9.0, 2.0 / 11.0, 2.0 / 13.0, 2.0 / 15.0, 2.0 / 17.0];
    let ix = x.to_bits();
    let k = (ix.wrapping_sub(SQRT_HALF) as i64) >> 52;
    let m = f64::from_bits(ix.wrapping_sub((k as u64) << 52));
    let f = m - 1.0;
    let s = f / (2.0 + f);
    let s2 = s * s;
    let mut q = C[7];
    for &c in C[..7].iter().rev() {
        q = fma(q, s2, c);
    }
    let ln_m = fma(s * s2, q, 2.0 * s);
    let kd = int_to_f64(k);
    fma(kd, LN2_HI, fma(kd, LN2_LO, ln_m))
}

/// `e^x` for `|x| < 708` (where `2^k` below is a normal double), without tables:
/// `x = k ln 2 + r` (`k` the nearest integer to `x/ln 2`, by the 1.5·2^52 shift; `r` by two
/// FMAs with the two-part `ln 2`, `|r| ≤ ln 2 / 2`),
/// `e^r = Σ_{j ≤ 11} r^j / j!` (truncation below `r¹²/12! · e^r < 10⁻¹⁴` relative), times `2^k`
/// built in the exponent bits. Relative error about 10⁻¹⁴.
#[inline(always)]
fn exp_table_free(x: f64) -> f64 {
    const INV_LN2: f64 = std::f64::consts::LOG2_E;
    const SHIFT: f64 = 6755399441055744.0; // 1.5 · 2^52
    const C: [f64; 12] = [
        1.0,
        1.0,
        1.0 / 2.0,
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 120.0,
        1.0 / 720.0,
        1.0 / 5040.0,
        1.0 / 40320.0,
        1.0 / 362880.0,
        1.0 / 3628800.0,
        1.0 / 39916800.0,
    ];
    let kd = fma(x, INV_LN2, SHIFT);
    let k = kd.to_bits().wrapping_sub(SHIFT.to_bits());
    let kd = kd - SHIFT;
    let r = fma(kd, -LN2_LO, fma(kd, -LN2_HI, x));
    let r2 = r * r;
    // Estrin's scheme in pairs: shorter dependency chains than Horner, the same operations count
    let pair = |j: usize| fma(r, C[j + 1], C[j]);
    let (p0, p1, p2, p3, p4, p5) = (pair(0), pair(2), pair(4), pair(6), pair(8), pair(10));
    let r4 = r2 * r2;
    let q0 = fma(p1, r2, p0);
    let q1 = fma(p3, r2, p2);
    let q2 = fma(p5, r2, p4);
    let p = fma(fma(q2, r4, q1), r4, q0);
    p * f64::from_bits(k.wrapping_add(1023) << 52)
}

/// `x^y` for `f32` lanes as `e^(y ln x)` in double, from table-free `ln` and `exp`
/// ([`ln_table_free`], [`exp_table_free`]: no table gathers, so each vector pass costs arithmetic only):
/// `y ln x` within about `2^-52 |y| max(|ln x|, 1)` absolute, so the power is within about
/// 10⁻¹⁴ relative for the model's exponents before it is rounded to `f32` once, and the
/// correctly rounded `f32` power but where that lies so close to a midpoint between two `f32`
/// (then one ulp off; the tests bound how often). Main path: `x` positive and finite, `y`
/// finite, `|y ln x| < 708` (so `f32` overflow to ∞ and underflow to subnormals and 0 too, by
/// the one rounding of the double power); elsewhere the C library's `pow` on the widened
/// values, rounded, and `x^±0 = 1`, `1^y = 1` and `+0^y = +0` (`y > 0`) exactly, as in
/// [`pow_n`].
#[inline(always)]
fn pow_single_n<const N: usize>(x: &[f32; N], y: &[f32; N]) -> [f32; N] {
    let mut r = [0.0f32; N];
    let mut main = [true; N];
    let mut all = true;
    for i in 0..N {
        let (xd, yd) = (f64::from(x[i]), f64::from(y[i]));
        let e = yd * ln_table_free(xd);
        let (v, exact) = pow_exact(xd, yd, exp_table_free(e));
        r[i] = v as f32;
        let finite = (x[i].to_bits().wrapping_sub(1) < 0x7f7f_ffff) & (y[i].abs() < f32::INFINITY);
        main[i] = (finite & (e.abs() < 708.0)) | exact;
        all &= main[i];
    }
    if !all {
        for i in 0..N {
            if !main[i] {
                r[i] = libm_pow(x[i].into(), y[i].into()) as f32;
            }
        }
    }
    r
}

/// `e^x` for `f32` lanes: [`exp_table_free`] on the widened value (within about 10⁻¹⁴
/// relative; no table gathers), rounded to `f32` once: the correctly rounded `f32` but where
/// `e^x` lies that close to a midpoint between two `f32` (then one ulp off; the tests bound
/// how often). Main path `|x| < 708`, which holds every `x` whose `e^x` is a finite nonzero
/// `f32` (and `f32` overflow to ∞ and underflow to subnormals and 0 come from the one
/// rounding); elsewhere (NaN, ±∞, `|x| ≥ 708`) the C library's `exp` on the widened value,
/// rounded.
#[inline(always)]
fn exp_single_n<const N: usize>(x: &[f32; N]) -> [f32; N] {
    let main = |x: f32| x.abs() < 708.0;
    let mut r = [0.0f32; N];
    let mut all = true;
    for i in 0..N {
        r[i] = exp_table_free(x[i].into()) as f32;
        all &= main(x[i]);
    }
    if !all {
        for i in 0..N {
            if !main(x[i]) {
                r[i] = f64::from(x[i]).exp() as f32;
            }
        }
    }
    r
}

/// Whether the vector kernels compute this machine's C library's bits: the CPU has AVX2 and
/// FMA (or the kernels run as the C library anyway), the C library is glibc ≥ 2.28, and a check
/// of 2^16 arguments of each kernel in the model's ranges finds no difference. Computed once
/// per process, at the first batch that asks.
pub fn agrees_with_libm() -> bool {
    static AGREES: OnceLock<bool> = OnceLock::new();
    *AGREES.get_or_init(|| glibc_algorithms() && self_check())
}

/// The C library is glibc 2.28 or later (the version of its `exp`, `log` and `pow`).
fn glibc_algorithms() -> bool {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        extern "C" {
            fn gnu_get_libc_version() -> *const std::ffi::c_char;
        }
        // SAFETY: glibc returns a static NUL-terminated string
        let v = unsafe { std::ffi::CStr::from_ptr(gnu_get_libc_version()) };
        let mut parts = v.to_str().unwrap_or("").split('.').map(|p| p.parse::<u32>().unwrap_or(0));
        let (major, minor) = (parts.next().unwrap_or(0), parts.next().unwrap_or(0));
        (major, minor) >= (2, 28)
    }
    #[cfg(not(all(target_os = "linux", target_env = "gnu")))]
    false
}

/// A uniform number in `[0, 1)` from the splitmix64 stream `seed` (the arguments of the checks).
fn unit(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_add(0x9E3779B97F4A7C15);
    let mut z = *seed;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
}

/// Compares the kernels of the CPU's widest variant (the others compute the same bits) with
/// the C library on 2^16 arguments each.
fn self_check() -> bool {
    let isa = detected();
    let mut s = 0x7c3a_91d5_u64;
    let mut unit = move || unit(&mut s);
    const N: usize = 16;
    for round in 0..(1 << 16) / N {
        let x: [f64; N] = std::array::from_fn(|_| 10f64.powf(-4.0 + 8.0 * unit()));
        let y: [f64; N] = std::array::from_fn(|_| -3.0 + 6.0 * unit());
        let e: [f64; N] = std::array::from_fn(|_| -40.0 + 80.0 * unit());
        let xl = if round % 2 == 0 { x } else { x.map(|v| 0.9 + 0.2 * (v / 1e4)) };
        let (Some(p), Some(ex), Some(l)) = (by_isa::pow(isa, &x, &y), by_isa::exp(isa, &e), by_isa::ln(isa, &xl))
        else {
            return false;
        };
        let (pl, el, ll) = (pow_libm(&x, &y), exp_libm(&e), ln_libm(&xl));
        for i in 0..N {
            if p[i].to_bits() != pl[i].to_bits()
                || ex[i].to_bits() != el[i].to_bits()
                || l[i].to_bits() != ll[i].to_bits()
            {
                return false;
            }
        }
    }
    true
}

/// The instruction-set variant of the vector kernels and of the model's hot blocks, chosen at
/// run time (the results are the same), narrowest first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Isa {
    /// The default target's instruction set (SSE2 on x86-64); the kernels are the C library's.
    Portable,
    /// AVX2 + FMA.
    Avx2,
    /// AVX-512F/VL/DQ + FMA.
    Avx512,
}

thread_local! {
    /// The variant of the batch running on this thread ([`crate::BatchOptions::isa`]), `None`
    /// for the CPU's widest. Set only by [`scoped`] for the duration of a batch's task, so one
    /// caller's choice never reaches another's runs.
    static CHOSEN: Cell<Option<Isa>> = const { Cell::new(None) };
}

/// The variant in use on this thread: the one of the running batch, else the widest this CPU
/// has ([`detected`]).
#[inline(always)]
pub fn isa() -> Isa {
    CHOSEN.with(Cell::get).unwrap_or_else(detected)
}

/// Checks that this CPU has the instructions of `variant`.
pub fn check(variant: Isa) -> Result<(), crate::BatchError> {
    let widest = detected();
    if variant > widest {
        return Err(crate::BatchError::Isa { requested: variant, widest });
    }
    Ok(())
}

/// Runs `f` with `variant` (`None`: the CPU's widest) as this thread's variant, and restores
/// the previous one afterwards, also when `f` panics. The variant must have been [`check`]ed.
pub(crate) fn scoped<T>(variant: Option<Isa>, f: impl FnOnce() -> T) -> T {
    struct Restore(Option<Isa>);
    impl Drop for Restore {
        fn drop(&mut self) {
            CHOSEN.with(|c| c.set(self.0));
        }
    }
    let _restore = Restore(CHOSEN.with(|c| c.replace(variant)));
    f()
}

/// The widest variant this CPU runs.
#[inline(always)]
pub fn detected() -> Isa {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::is_x86_feature_detected as has;
        if has!("avx512f") && has!("avx512vl") && has!("avx512dq") && has!("fma") && has!("avx2") {
            return Isa::Avx512;
        }
        if has!("avx2") && has!("fma") {
            return Isa::Avx2;
        }
    }
    Isa::Portable
}

/// Runs `block` in a function compiled for the variant [`isa`] picks, so that what it inlines
/// (the model's hot blocks, see `Real::vectorized`) is compiled for it too.
#[inline(always)]
pub fn with_isa<B: Block>(block: B) -> B::Output {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx512f,avx512vl,avx512dq,avx2,fma")]
        unsafe fn avx512<B: Block>(block: B) -> B::Output {
            block.run()
        }
        #[target_feature(enable = "avx2,fma")]
        unsafe fn avx2<B: Block>(block: B) -> B::Output {
            block.run()
        }
        // SAFETY: the CPU has the features of the variant (`detected`, or checked by `check` before `scoped` set it)
        match isa() {
            Isa::Avx512 => return unsafe { avx512(block) },
            Isa::Avx2 => return unsafe { avx2(block) },
            Isa::Portable => {}
        }
    }
    block.run()
}

/// The compiled variants of each lane loop, its run-time dispatch and its by-variant entry point.
///
/// Variants: the portable one (the default target's instruction set: the C library lane by
/// lane) and, on x86-64, one for AVX2 + FMA and one for AVX-512F (+ VL/DQ) chosen at run time,
/// which compute glibc's FMA build's bits (every operation a correctly rounded IEEE
/// operation, `+ − × fma` explicit; Rust never contracts `a * b + c`).
macro_rules! kernels {
    ($($(#[$doc:meta])* $name:ident = $lanes:ident / $libm:ident($($a:ident),+): $t:ty;)+) => {
        mod variants {
            $(pub mod $name {
                use crate::kernels::*;
                #[inline(never)]
                pub fn portable<const N: usize>($($a: &[$t; N]),+) -> [$t; N] {
                    $libm($($a),+)
                }
                #[cfg(target_arch = "x86_64")]
                #[target_feature(enable = "avx2,fma")]
                pub unsafe fn avx2<const N: usize>($($a: &[$t; N]),+) -> [$t; N] {
                    $lanes($($a),+)
                }
                #[cfg(target_arch = "x86_64")]
                #[target_feature(enable = "avx512f,avx512vl,avx512dq,avx2,fma")]
                pub unsafe fn avx512<const N: usize>($($a: &[$t; N]),+) -> [$t; N] {
                    $lanes($($a),+)
                }
            })+
        }

        $($(#[$doc])*
        #[inline]
        pub fn $name<const N: usize>($($a: &[$t; N]),+) -> [$t; N] {
            // SAFETY: the CPU has the features of the variant (`detected`, or checked by `check` before `scoped` set it)
            #[cfg(target_arch = "x86_64")]
            match isa() {
                Isa::Avx512 => return unsafe { variants::$name::avx512($($a),+) },
                Isa::Avx2 => return unsafe { variants::$name::avx2($($a),+) },
                Isa::Portable => {}
            }
            variants::$name::portable($($a),+)
        })+

        /// Each compiled variant explicitly (for tests and benchmarks of the dispatch): `None`
        /// where the CPU lacks its features.
        pub mod by_isa {
            use super::{detected, variants, Isa};
            $(#[doc = concat!("`", stringify!($name), "` computed by `variant`; `None` where the CPU lacks")]
            #[doc = "its features."]
            pub fn $name<const N: usize>(variant: Isa, $($a: &[$t; N]),+) -> Option<[$t; N]> {
                // SAFETY: the CPU has the features of the variant (checked against `detected`)
                match (variant, detected()) {
                    (Isa::Portable, _) => Some(variants::$name::portable($($a),+)),
                    #[cfg(target_arch = "x86_64")]
                    (Isa::Avx2, Isa::Avx2 | Isa::Avx512) => Some(unsafe { variants::$name::avx2($($a),+) }),
                    #[cfg(target_arch = "x86_64")]
                    (Isa::Avx512, Isa::Avx512) => Some(unsafe { variants::$name::avx512($($a),+) }),
                    _ => None,
                }
            })+
        }
    };
}

kernels! {
    /// `e^x` lane-wise.
    exp = exp_n / exp_libm(x): f64;
    /// `ln x` lane-wise.
    ln = ln_n / ln_libm(x): f64;
    /// `x^y` lane-wise, C `pow` semantics.
    pow = pow_n / pow_libm(x, y): f64;
    /// `x^y` lane-wise in single precision ([`crate::Single`]), C `powf` semantics: within about
    /// 1e-14 relative of the exact power before rounding to `f32` ([`pow_single_n`]), so the
    /// correctly rounded `f32` but where the power lies that close to a midpoint between two
    /// `f32` (then one ulp off); the C library's `pow` on the widened values, rounded, in the
    /// portable variant and off the main path.
    pow_single = pow_single_n / pow_single_libm(x, y): f32;
    /// `e^x` lane-wise in single precision ([`crate::Single`]): within about 1e-14 relative
    /// before rounding to `f32` ([`exp_single_n`]); the C library's `exp` on the widened values,
    /// rounded, in the portable variant and off the main path.
    exp_single = exp_single_n / exp_single_libm(x): f32;
}

#[cfg(test)]
mod tests {
    use super::*;

    use super::unit as rng;

    /// The same bits, or both NaN.
    fn same(a: f64, b: f64) -> bool {
        (a.is_nan() && b.is_nan()) || a.to_bits() == b.to_bits()
    }

    const SPECIALS: [f64; 24] = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        0.5,
        -0.5,
        2.0,
        -2.0,
        3.0,
        -3.0,
        2.5,
        -2.5,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        f64::MIN_POSITIVE,
        5e-324,
        -5e-324,
        f64::MAX,
        -f64::MAX,
        1e-310,
        1.0 + f64::EPSILON,
        1.0 - f64::EPSILON / 2.0,
        9007199254740993.0,
    ];

    #[test]
    fn special_values_equal_glibc() {
        let mut ys = SPECIALS.to_vec();
        ys.extend([
            9007199254740992.0,
            4503599627370497.0,
            -4503599627370497.0,
            1e300,
            -1e300,
            0.1,
            -0.1,
            1e-300,
            1e-19,
            1e-20,
            1075.0,
            -1075.0,
            1024.0,
        ]);
        let mut xs = SPECIALS.to_vec();
        xs.extend([
            10.0,
            -10.0,
            0.1,
            1e300,
            1e-300,
            -1e-300,
            1.5,
            -1.5,
            709.782712893384,
            709.7827128933841,
            -708.3964185322641,
            -708.4,
            -744.0,
            -745.1332191019411,
            -745.1332191019412,
            -746.0,
            710.0,
            512.0,
            -512.0,
            511.9999999999999,
            1024.0,
            5.551115123125783e-17,
            5.551115123125782e-17,
            1e-20,
            -1e-20,
            0.9375,
            1.064697265625,
            1.0646972656249998,
        ]);
        let mut bad = Vec::new();
        for &x in &xs {
            for (name, g, w) in [("exp", exp_1(x), x.exp()), ("ln", ln_1(x), x.ln())] {
                if !same(g, w) {
                    bad.push(format!("{name}({x:e}) = {g:e}, glibc {w:e}"));
                }
            }
            for &y in &ys {
                let (g, w) = (pow_1(x, y), x.powf(y));
                let lanes = pow(&[x, 2.0, x, 0.5], &[y, 0.3, y, -1.7]);
                if !same(g, w) || !same(lanes[0], w) || !same(lanes[2], w) {
                    bad.push(format!("pow({x:e}, {y:e}) = {g:e} / {:e}, glibc {w:e}", lanes[0]));
                }
            }
        }
        for (x, y) in [(-f64::NAN, 0.0), (1.0, -f64::NAN)] {
            assert!(same(pow_1(x, y), x.powf(y)));
        }
        assert!(bad.is_empty(), "{}", bad.join("\n"));
    }

    fn samples() -> usize {
        if cfg!(debug_assertions) {
            1 << 17
        } else {
            1 << 21
        }
    }

    /// Arguments of `gen` (16 at a time, through the lane loops and the one-lane functions)
    /// where `f` differs from the C library's `g`.
    fn differences(
        seed: u64,
        gen: impl Fn(&mut u64) -> (f64, f64),
        lanes: impl Fn(&[f64; 16], &[f64; 16]) -> [f64; 16],
        one: impl Fn(f64, f64) -> f64,
        g: impl Fn(f64, f64) -> f64,
    ) -> Vec<(f64, f64)> {
        let mut s = seed;
        let mut bad = Vec::new();
        for _ in 0..samples() / 16 {
            let args: [(f64, f64); 16] = std::array::from_fn(|_| gen(&mut s));
            let (x, y) = (args.map(|a| a.0), args.map(|a| a.1));
            let v = lanes(&x, &y);
            for i in 0..16 {
                let w = g(x[i], y[i]);
                if !same(v[i], w) || !same(one(x[i], y[i]), w) {
                    bad.push((x[i], y[i]));
                }
            }
        }
        bad
    }

    #[test]
    fn random_arguments_equal_glibc_bit_for_bit() {
        let exp_case = |seed, lo: f64, hi: f64| {
            differences(seed, |s| (lo + (hi - lo) * rng(s), 0.0), |x, _| exp(x), |x, _| exp_1(x), |x, _| x.exp())
        };
        let ln_case = |seed, gen: fn(&mut u64) -> f64| {
            differences(seed, |s| (gen(s), 0.0), |x, _| ln(x), |x, _| ln_1(x), |x, _| x.ln())
        };
        let pow_case = |seed, gen: fn(&mut u64) -> (f64, f64)| differences(seed, gen, pow, pow_1, f64::powf);
        let cases = [
            ("exp, x ∈ [-745, 710]", exp_case(1, -745.0, 710.0)),
            ("exp, x ∈ [-1, 1]", exp_case(2, -1.0, 1.0)),
            ("exp, x ∈ [-40, 40]", exp_case(3, -40.0, 40.0)),
            // every positive double, subnormals included (log-uniform)
            (
                "ln, all positive doubles",
                ln_case(4, |s| f64::from_bits((rng(s) * 0x7fefffffffffffffu64 as f64) as u64)),
            ),
            ("ln, x ∈ [0.5, 1.5]", ln_case(5, |s| 0.5 + rng(s))),
            ("ln, x near 1", ln_case(6, |s| 0.93 + 0.14 * rng(s))),
            // x log-uniform in [1e-300, 1e300], |y ln x| ≤ 745: finite, subnormal and zero results
            (
                "pow, |y ln x| ≤ 745",
                pow_case(7, |s| {
                    let x = 10f64.powf(-300.0 + 600.0 * rng(s));
                    (x, (-745.0 + 1454.0 * rng(s)) / x.ln())
                }),
            ),
            ("pow, x ∈ (0, 1e4], y ∈ [-3, 3]", pow_case(8, |s| (1e4 * rng(s), -3.0 + 6.0 * rng(s)))),
            ("pow, x near 1", pow_case(9, |s| (0.999 + 0.002 * rng(s), -30.0 + 60.0 * rng(s)))),
            ("pow, x < 0, integer y", pow_case(10, |s| (-100.0 * rng(s), (-60.0 + 120.0 * rng(s)).round()))),
        ];
        let mut report = String::new();
        for (name, bad) in &cases {
            if !bad.is_empty() {
                report +=
                    &format!("{name}: {} of {} differ, e.g. {:?}\n", bad.len(), samples(), &bad[..bad.len().min(3)]);
            }
        }
        assert!(report.is_empty(), "vector kernels against the C library:\n{report}");
    }

    /// `f32` ulps between `a` and `b` (0 for the same bits or both NaN; ∞ where the sign or
    /// NaN-ness differ).
    fn ulps(a: f32, b: f32) -> f64 {
        if (a.is_nan() && b.is_nan()) || a.to_bits() == b.to_bits() {
            0.0
        } else if a.is_nan() || b.is_nan() || a.is_sign_negative() != b.is_sign_negative() {
            f64::INFINITY
        } else {
            (f64::from(a.to_bits()) - f64::from(b.to_bits())).abs()
        }
    }

    /// Over `samples()` results, 16 at a time from `batch` (a float32 kernel's and the C
    /// library's rounded values), asserts that they are never more than one ulp apart, and one
    /// ulp at most once in 10^5; `what` names the kernel and the range.
    fn assert_rarely_one_ulp_off(what: &str, mut batch: impl FnMut() -> ([f32; 16], [f32; 16])) {
        let (mut worst, mut off) = (0.0f64, 0usize);
        for _ in 0..samples() / 16 {
            let (got, want) = batch();
            for i in 0..16 {
                let d = ulps(got[i], want[i]);
                worst = worst.max(d);
                off += usize::from(d > 0.0);
            }
        }
        eprintln!("{what}: {off} of {} one ulp off the rounded C library value", samples());
        assert!(worst <= 1.0 && off * 100_000 <= samples(), "{what}: {off} of {} off, worst {worst} ulp", samples());
    }

    /// `pow_single` against the C library's `pow` of the widened arguments rounded to `f32`
    /// (the correctly rounded `f32` power but for rare double roundings): never more than one
    /// ulp apart, one ulp at most once in 10^5 arguments, in every range; the same bits for
    /// every special value and in every compiled variant.
    #[test]
    fn pow_single_is_the_rounded_power() {
        assert_eq!((LN2_HI.to_bits(), LN2_LO.to_bits()), (0x3fe62e42fee00000, 0x3dea39ef35793c76));
        let want = |x: f32, y: f32| libm_pow(x.into(), y.into()) as f32;
        type Gen<'a> = &'a dyn Fn(&mut u64) -> (f32, f32);
        let cases: [(&str, Gen); 7] = [
            ("x ∈ (0, 1e4], y ∈ [-3, 3]", &|s| ((1e4 * rng(s)) as f32, (-3.0 + 6.0 * rng(s)) as f32)),
            ("x ∈ (0, 100], y ∈ [-30, 30] (the allometries' steep exponents)", &|s| {
                ((100.0 * rng(s)) as f32, (-30.0 + 60.0 * rng(s)) as f32)
            }),
            ("x near 1", &|s| ((0.999 + 0.002 * rng(s)) as f32, (-30.0 + 60.0 * rng(s)) as f32)),
            ("|y ln x| ≤ 110: overflow, subnormal and zero results", &|s| {
                let x = 10f64.powf(-40.0 + 78.0 * rng(s));
                (x as f32, ((-110.0 + 220.0 * rng(s)) / x.ln()) as f32)
            }),
            ("|y ln x| ≤ 800: the main path's end at 708", &|s| {
                let x = 10f64.powf(-40.0 + 78.0 * rng(s));
                (x as f32, ((-800.0 + 1600.0 * rng(s)) / x.ln()) as f32)
            }),
            ("x < 0, integer y", &|s| ((-100.0 * rng(s)) as f32, (-20.0 + 40.0 * rng(s)).round() as f32)),
            ("tiny y", &|s| ((1e3 * rng(s)) as f32, (1e-20 * (rng(s) - 0.5)) as f32)),
        ];
        for (name, gen) in cases {
            let mut s = 3;
            assert_rarely_one_ulp_off(&format!("pow_single, {name}"), || {
                let args: [(f32, f32); 16] = std::array::from_fn(|_| gen(&mut s));
                let (x, y) = (args.map(|a| a.0), args.map(|a| a.1));
                (pow_single(&x, &y), std::array::from_fn(|i| want(x[i], y[i])))
            });
        }
        let sp = [
            0.0f32,
            -0.0,
            1.0,
            -1.0,
            0.5,
            -2.0,
            2.5,
            3.0,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            f32::MIN_POSITIVE,
            1e-45,
            f32::MAX,
            -f32::MAX,
            1e30,
        ];
        for &x in &sp {
            for &y in &sp {
                let g = pow_single(&[x], &[y])[0];
                assert_eq!(ulps(g, want(x, y)), 0.0, "pow_single({x:e}, {y:e}) = {g:e}");
            }
        }
        let mut s = 17;
        let x: [f32; 16] = std::array::from_fn(|i| if i % 5 == 0 { sp[i] } else { (50.0 * rng(&mut s)) as f32 });
        let y: [f32; 16] = std::array::from_fn(|_| (-4.0 + 8.0 * rng(&mut s)) as f32);
        let p = pow_single(&x, &y);
        for isa in [Isa::Avx2, Isa::Avx512] {
            if let Some(q) = by_isa::pow_single(isa, &x, &y) {
                assert_eq!(q.map(f32::to_bits), p.map(f32::to_bits), "{isa:?}");
            }
        }
        for i in 0..16 {
            assert_eq!(pow_single(&[x[i]], &[y[i]])[0].to_bits(), p[i].to_bits(), "lane {i} alone");
        }
    }

    /// `exp_single` against the C library's `exp` of the widened argument rounded to `f32`, as
    /// `pow_single` above: at most one ulp apart, and that at most once in 10^5 arguments, over
    /// the model's exponents, `f32`'s overflow and underflow and the main path's end at 708; the
    /// same bits for every special value, in every compiled variant and lane by lane.
    #[test]
    fn exp_single_is_the_rounded_exponential() {
        let want = |x: f32| f64::from(x).exp() as f32;
        let cases: [(&str, f64, f64); 4] = [
            ("x ∈ [-2, 2]", -2.0, 2.0),
            ("x ∈ [-30, 30]", -30.0, 30.0),
            ("x ∈ [-110, 100]: overflow, subnormal and zero results", -110.0, 100.0),
            ("x ∈ [-800, 800]: the main path's end at 708", -800.0, 800.0),
        ];
        for (name, lo, hi) in cases {
            let mut s = 7;
            assert_rarely_one_ulp_off(&format!("exp_single, {name}"), || {
                let x: [f32; 16] = std::array::from_fn(|_| (lo + (hi - lo) * rng(&mut s)) as f32);
                (exp_single(&x), x.map(want))
            });
        }
        let sp = [
            0.0f32,
            -0.0,
            1.0,
            -1.0,
            88.72,
            88.73,
            -103.97,
            -104.0,
            707.9,
            708.0,
            -708.0,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            f32::MAX,
            -f32::MAX,
        ];
        for &x in &sp {
            let g = exp_single(&[x])[0];
            assert_eq!(ulps(g, want(x)), 0.0, "exp_single({x:e}) = {g:e}");
        }
        let got = exp_single(&sp);
        for isa in [Isa::Avx2, Isa::Avx512] {
            if let Some(q) = by_isa::exp_single(isa, &sp) {
                assert_eq!(q.map(f32::to_bits), got.map(f32::to_bits), "{isa:?}");
            }
        }
        let mut s = 11;
        let x: [f32; 16] =
            std::array::from_fn(|i| if i % 5 == 0 { sp[i] } else { (-20.0 + 40.0 * rng(&mut s)) as f32 });
        let got = exp_single(&x);
        for i in 0..16 {
            assert_eq!(exp_single(&[x[i]])[0].to_bits(), got[i].to_bits(), "lane {i} alone");
        }
    }

    /// The vector code, not the C library fallback, computes the model's arguments: every
    /// one of them lies on the main paths.
    #[test]
    fn main_paths_cover_the_model_ranges() {
        let mut s = 5;
        for _ in 0..10_000 {
            let (x, y) = (1e-4 + 1e4 * rng(&mut s), -3.0 + 6.0 * rng(&mut s));
            if y.abs() > 1e-3 {
                let (v, main) = pow_core(x, y);
                assert!(main && same(v, x.powf(y)), "pow({x:e}, {y:e})");
            }
            let e = -40.0 + 80.0 * rng(&mut s);
            assert!(exp_main(e) && same(exp_core(e), e.exp()), "exp({e:e})");
            assert!(ln_main(x) && same(ln_core(x), x.ln()), "ln({x:e})");
            let n = 0.95 + 0.1 * rng(&mut s);
            assert!(ln_main(n) && same(ln_core(n), n.ln()), "ln({n:e})");
        }
        // and the special values are not
        assert!(!exp_main(0.0) && !exp_main(f64::NAN) && !exp_main(800.0) && !ln_main(0.0) && !ln_main(-1.0));
        assert!(!pow_core(-2.0, 3.0).1 && !pow_core(2.0, 0.0).1 && !pow_core(0.0, 2.0).1 && !pow_core(1e300, 3.0).1);
    }

    #[test]
    fn widths_dispatch_and_positions_agree_bitwise() {
        let mut s = 11;
        let xs: Vec<f64> = (0..64).map(|i| if i % 9 == 0 { SPECIALS[i % 24] } else { 50.0 * rng(&mut s) }).collect();
        let ys: Vec<f64> = (0..64).map(|_| -4.0 + 8.0 * rng(&mut s)).collect();
        let x8: [f64; 8] = std::array::from_fn(|i| xs[i]);
        let y8: [f64; 8] = std::array::from_fn(|i| ys[i]);
        let (p8, e8, l8) = (pow(&x8, &y8), exp(&y8), ln(&x8));
        // every compiled variant this CPU has (portable: the C library, AVX2 + FMA, AVX-512)
        for isa in [Isa::Portable, Isa::Avx2, Isa::Avx512] {
            if let (Some(p), Some(e), Some(l)) =
                (by_isa::pow(isa, &x8, &y8), by_isa::exp(isa, &y8), by_isa::ln(isa, &x8))
            {
                for i in 0..8 {
                    assert_eq!(p[i].to_bits(), p8[i].to_bits(), "pow {isa:?} lane {i}");
                    assert_eq!(e[i].to_bits(), e8[i].to_bits(), "exp {isa:?} lane {i}");
                    assert_eq!(l[i].to_bits(), l8[i].to_bits(), "ln {isa:?} lane {i}");
                }
            }
        }
        for i in 0..8 {
            let p4 = pow(&[x8[i], 1.0, 2.0, 3.0], &[y8[i], 0.5, 0.5, 0.5])[0];
            let p1 = pow(&[x8[i]], &[y8[i]])[0];
            for v in [p4, p1, pow_1(x8[i], y8[i]), x8[i].powf(y8[i])] {
                assert!(same(v, p8[i]), "pow lane {i}");
            }
            assert_eq!(exp(&[y8[i]])[0].to_bits(), e8[i].to_bits());
            assert!(same(ln(&[x8[i], 7.0, 7.0, 7.0])[0], l8[i]));
        }
    }

    /// On x86-64 with glibc and AVX2 + FMA (the machines r3PG's results are checked on) the
    /// vector kernels are the C library's, so `--math exact` runs on them.
    #[test]
    fn kernels_agree_with_this_c_library() {
        if cfg!(all(target_arch = "x86_64", target_os = "linux", target_env = "gnu")) && detected() >= Isa::Avx2 {
            assert!(agrees_with_libm());
        } else {
            eprintln!("not x86-64 glibc with AVX2 + FMA: agrees_with_libm() = {}", agrees_with_libm());
        }
    }
}
