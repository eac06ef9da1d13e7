//! Tree size: dbh, basal area, height, live-crown length, crown width and the foliage:stem
//! ratio pFS from the mean stem mass, with the optional Weibull size-distribution bias
//! correction (Duursma & Robinson 2003; Forrester et al. 2021). r3PG's `s_sizeDist_correct`.

use crate::catalogue::{Parameters, SizeDist};
use crate::constants::{pi, PI};
use crate::corrections::Corrections;
use crate::inputs::HeightModel;
use crate::real::{Block, Mask, PowCache, Real};
use crate::state::{Bias, Cohort};

/// Γ(x) by the truncated Stirling series r3PG uses (with e ≈ 2.718282; relative error up to
/// −5e−4 near x = 1). Kept as it is because the bias correction depends on it.
#[inline(always)]
pub fn gamma_stirling<R: Real>(x: R) -> R {
    let c = R::cst;
    x.powf(x - c(0.5))
        * c(crate::constants::E_GAMMA).powf(-x)
        * c(2.0 * PI).powf(c(0.5))
        * (c(1.0) + c(1.0) / (c(12.0) * x) + c(1.0) / (c(288.0) * x.sq())
            - c(139.0) / (c(51840.0) * x.powf(c(3.0)))
            - c(571.0) / (c(2488320.0) * x.powf(c(4.0))))
}

/// Γ(x) for x > 0 to double precision (relative error below 1e-14): Stirling's series of
/// ln Γ to the x⁻⁹ term (Abramowitz & Stegun 1964, 6.1.41) at x + 10, brought back by the
/// recurrence Γ(x) = Γ(x + 10) / (x (x + 1) ⋯ (x + 9)) (A&S 6.1.15). The correction D13's Γ.
#[inline(always)]
pub fn gamma<R: Real>(x: R) -> R {
    let c = R::cst;
    let mut product = x;
    for k in 1..10 {
        product = product * (x + c(k as f64));
    }
    let y = x + c(10.0);
    let inv = c(1.0) / y;
    let inv2 = inv * inv;
    let series = inv
        * (c(1.0 / 12.0)
            + inv2 * (c(-1.0 / 360.0) + inv2 * (c(1.0 / 1260.0) + inv2 * (c(-1.0 / 1680.0) + inv2 * c(1.0 / 1188.0)))));
    let ln_gamma_y = (y - c(0.5)) * y.ln() - y + c(0.5 * (2.0 * std::f64::consts::PI).ln()) + series;
    ln_gamma_y.exp() / product
}

/// Γ of the Weibull moments: r3PG's [`gamma_stirling`], or [`gamma`] with D13.
#[inline(always)]
fn weibull_gamma<R: Real>(x: R, corrections: Corrections) -> R {
    if corrections.has(Corrections::D13) {
        gamma(x)
    } else {
        gamma_stirling(x)
    }
}

/// Species-level inputs of the size routine that do not change within a month.
pub struct SizeContext<'a, R> {
    /// Parameters of every species.
    pub pars: &'a [&'a Parameters<R>],
    /// Size-distribution coefficients of every species.
    pub size_dist: &'a [&'a SizeDist<R>],
    /// Exponent of pFS = pfs_const · DBH^pfs_power, per species.
    pub pfs_power: &'a [R],
    /// Coefficient of pFS = pfs_const · DBH^pfs_power, per species.
    pub pfs_const: &'a [R],
    /// Age of every species this month (years).
    pub age: &'a [f64],
    /// Wood basic density of every species this month (t DM/m³).
    pub wood_density: &'a [R],
    /// Height and live-crown-length allometry.
    pub height_model: HeightModel,
    /// Whether the Weibull bias correction is on.
    pub correct_bias: bool,
    /// The corrections of the run (D10 relative height, D13 constants and Γ).
    pub corrections: Corrections,
}

/// The powers of one cohort's size routine that repeat from call to call (one site each).
pub type SizePowers<R> = PowCache<R, 12>;

/// Call sites of [`SizePowers`].
mod site {
    pub const DBH: usize = 0;
    pub const CROWN_DBH: usize = 1;
    pub const CROWN_H: usize = 2;
    pub const CROWN_C: usize = 3;
    pub const CROWN_RH: usize = 4;
    pub const PFS: usize = 5;
    pub const H_DBH: usize = 6;
    pub const H_C: usize = 7;
    pub const LCL_DBH: usize = 8;
    pub const LCL_LAI: usize = 9;
    pub const LCL_C: usize = 10;
    pub const LCL_RH: usize = 11;
}

/// Stand competition index `Σ wood_density · basal_area` (t/m³ · m²/ha).
#[inline(always)]
pub fn competition<R: Real>(sp: &[Cohort<R>], wood_density: &[R]) -> R {
    sp.iter().zip(wood_density).fold(R::cst(0.0), |a, (s, &rho)| a + rho * s.basal_area)
}

/// `exp(a0 + aB ln D + arh ln rh + at ln age + aC ln C)`: one Weibull quantity's regression.
#[inline(always)]
fn weibull_regression<R: Real>(co: [R; 5], ln_d: R, ln_rh: R, ln_age: R, ln_c: R) -> R {
    (co[0] + co[1] * ln_d + co[2] * ln_rh + co[3] * ln_age + co[4] * ln_c).exp()
}

/// Relative bias `½ n (n − 1) CV²` of a power law with exponent `n`.
#[inline(always)]
fn power_bias<R: Real>(n: R, cv: R) -> R {
    R::cst(0.5) * (n * (n - R::cst(1.0))) * cv.sq()
}

/// Clamps into [−0.5, 0.5], letting NaN through (r3PG's `p_min_max`).
#[inline(always)]
fn clamp_half<R: Real>(x: R) -> R {
    let x = x.set_where(x.gt(R::cst(0.5)), R::cst(0.5));
    x.set_where(x.lt(R::cst(-0.5)), R::cst(-0.5))
}

/// Scale, shape, location, coefficient of variation and Γ(1 + 1/shape) of one Weibull
/// distribution (of dbh or of stem mass) of a cohort.
struct Weibull<R> {
    scale: R,
    shape: R,
    location: R,
    cv: R,
}

#[inline(always)]
fn weibull<R: Real>(
    scale_co: [R; 5],
    shape_co: [R; 5],
    loc_co: [R; 5],
    logs: [R; 4],
    fallback_centre: R,
    corrections: Corrections,
) -> Weibull<R> {
    let c = R::cst;
    let [ln_d, ln_rh, ln_age, ln_c] = logs;
    let scale = weibull_regression(scale_co, ln_d, ln_rh, ln_age, ln_c);
    let shape = weibull_regression(shape_co, ln_d, ln_rh, ln_age, ln_c);
    let g1 = weibull_gamma(c(1.0) + c(1.0) / shape, corrections);
    let loc = weibull_regression(loc_co, ln_d, ln_rh, ln_age, ln_c);
    let no_location = loc_co.iter().fold(R::Mask::splat(true), |m, &x| m & x.eq(c(0.0)));
    let loc = R::select(no_location, fallback_centre - c(1.0) - scale * g1, loc);
    let loc = loc.set_where(loc.lt(c(0.01)), c(0.01));
    let mean = loc + scale * g1;
    let var = scale.sq() * (weibull_gamma(c(1.0) + c(2.0) / shape, corrections) - g1.sq());
    Weibull { scale, shape, location: loc, cv: var.powf(c(0.5)) / mean }
}

/// One call of r3PG's size routine for every cohort, up to the height: relative height (from
/// the heights before the call), bias terms, then dbh, basal area and height. The rest of the
/// routine, crown length, crown width and pFS, is [`Crowns`]: r3PG computes them in every call,
/// but a later call overwrites them before anything reads them but the call's own successor
/// (the second call of a pair reads the first's heights, dbh and basal area; the month's next
/// pair, after a mortality, recomputes all of it), so the model computes them once, from the
/// last call's values, where they are read (the same results, and no dead nodes on a
/// gradient's tape).
///
/// The relative height is `H / H̄` with `H̄ = Σ H N / Σ N`; where H̄ is 0 (every height 0, the
/// default aH = 0) r3PG has 0/0 = NaN (D10), and with [`Corrections::D10`] 1: each cohort is
/// as tall as the mean. It is kept in the cohort's bias terms (`height_rel`) for [`Crowns`].
///
/// `competition` is the stand competition index; `powers` remembers each cohort's powers
/// between calls.
#[inline(always)]
pub fn correct<R: Real>(sp: &mut [Cohort<R>], cx: &SizeContext<R>, competition: R, powers: &mut [SizePowers<R>]) {
    let c = R::cst;
    let zero = c(0.0);
    let hn = sp.iter().fold(zero, |a, s| a + s.height * s.stems_n);
    let n_sum = sp.iter().fold(zero, |a, s| a + s.stems_n);
    let mean_h = hn / n_sum;
    let pi = c(pi(cx.corrections));
    for (i, s) in sp.iter_mut().enumerate() {
        let p = cx.pars[i];
        let d = cx.size_dist[i];
        let height_rel = s.height / mean_h;
        let height_rel = if cx.corrections.has(Corrections::D10) {
            R::select(mean_h.gt(zero), height_rel, c(1.0))
        } else {
            height_rel
        };
        // the bias terms are updated in place (a copy of them costs more than their arithmetic
        // for wide lanes)
        let b = &mut s.bias;
        b.height_rel = height_rel;
        if cx.correct_bias {
            let logs = [s.dbh.ln(), height_rel.ln(), c(cx.age[i]).ln(), competition.ln()];
            let dw = weibull(
                [d.Dscale0, d.DscaleB, d.Dscalerh, d.Dscalet, d.DscaleC],
                [d.Dshape0, d.DshapeB, d.Dshaperh, d.Dshapet, d.DshapeC],
                [d.Dlocation0, d.DlocationB, d.Dlocationrh, d.Dlocationt, d.DlocationC],
                logs,
                s.dbh.round(),
                cx.corrections,
            );
            let ww = weibull(
                [d.wsscale0, d.wsscaleB, d.wsscalerh, d.wsscalet, d.wsscaleC],
                [d.wsshape0, d.wsshapeB, d.wsshaperh, d.wsshapet, d.wsshapeC],
                [d.wslocation0, d.wslocationB, d.wslocationrh, d.wslocationt, d.wslocationC],
                logs,
                s.biom_tree.round() / c(10.0),
                cx.corrections,
            );
            b.d_scale = dw.scale;
            b.d_shape = dw.shape;
            b.d_location = dw.location;
            b.cv_dbh = dw.cv;
            b.ws_scale = ww.scale;
            b.ws_shape = ww.shape;
            b.ws_location = ww.location;
            b.cv_ws = ww.cv;
            b.pfs_rel = clamp_half(power_bias(cx.pfs_power[i], dw.cv));
            b.height_rel_bias = clamp_half(power_bias(p.nHB, dw.cv));
            b.basal_area_rel = clamp_half(power_bias(c(2.0), dw.cv));
            b.lcl_rel = clamp_half(power_bias(p.nHLB, dw.cv));
            b.crown_rel = clamp_half(power_bias(p.nKB, dw.cv));
            // the stem-mass bias uses the inverted power law dbh = (ws/aWS)^(1/nWS)
            b.ws_rel = clamp_half(power_bias(c(1.0) / p.nWS, ww.cv));
        } else {
            b.pfs_rel = zero;
            b.basal_area_rel = zero;
            b.height_rel_bias = zero;
            b.lcl_rel = zero;
            b.crown_rel = zero;
            b.ws_rel = zero;
        }
        // no bias for cohorts of age 0 or without trees
        let off = c(cx.age[i]).eq(zero) | s.stems_n.eq(zero);
        for v in [
            &mut b.pfs_rel,
            &mut b.basal_area_rel,
            &mut b.height_rel_bias,
            &mut b.lcl_rel,
            &mut b.crown_rel,
            &mut b.ws_rel,
        ] {
            *v = v.set_where(off, zero);
        }

        let one = c(1.0);
        let pw = &mut powers[i];
        let b = &s.bias;
        s.dbh = pw.pow(site::DBH, s.biom_tree / p.aWS, one / p.nWS) * (one + b.ws_rel);
        s.basal_area = (s.dbh.sq() / c(4.0) * pi * s.stems_n / c(10000.0)) * (one + b.basal_area_rel);
        let allometry = Allometry { model: cx.height_model, p, dbh: s.dbh, competition, bias: b };
        s.height = allometry.height(pw);
    }
}

/// The end of r3PG's size routine for every cohort: live-crown length (capped at the height),
/// crown width (0 without leaves) and pFS, from the last call's dbh, height, relative height
/// and bias terms ([`correct`]), the stand's LAI and the competition index `competition` that
/// call used; in the lanes of `due` only (the others keep theirs).
pub struct Crowns<'a, 'c, R: Real> {
    /// The cohorts whose crowns and pFS are computed.
    pub sp: &'a mut [Cohort<R>],
    /// Their month-level inputs.
    pub cx: &'a SizeContext<'c, R>,
    /// The lanes whose crowns and pFS are computed.
    pub due: R::Mask,
    /// The competition index of the last call of the size routine.
    pub competition: R,
    /// Cached powers, one per cohort.
    pub powers: &'a mut [SizePowers<R>],
}

impl<R: Real> Block for Crowns<'_, '_, R> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        let (zero, one) = (R::cst(0.0), R::cst(1.0));
        let lai_total = self.sp.iter().fold(zero, |a, s| a + s.lai);
        for (i, s) in self.sp.iter_mut().enumerate() {
            let (p, pw, b) = (self.cx.pars[i], &mut self.powers[i], &s.bias);
            let allometry =
                Allometry { model: self.cx.height_model, p, dbh: s.dbh, competition: self.competition, bias: b };
            let lcl = allometry.live_crown_length(lai_total, b.height_rel, pw);
            let width = allometry.crown_width(s.height, b.height_rel, pw);
            let pfs = (self.cx.pfs_const[i] * pw.pow(site::PFS, s.dbh, self.cx.pfs_power[i])) * (one + b.pfs_rel);
            s.crown_width = R::select(self.due, width.set_where(s.lai.eq(zero), zero), s.crown_width);
            s.pfs = R::select(self.due, pfs, s.pfs);
            s.crown_length = R::select(self.due, lcl.set_where(lcl.gt(s.height), s.height), s.crown_length);
        }
    }
}

/// r3PG's two consecutive calls of the size routine (competition recomputed before each).
pub struct TwoCalls<'a, 'c, R: Real> {
    /// The cohorts whose sizes are computed.
    pub sp: &'a mut [Cohort<R>],
    /// Their month-level inputs.
    pub cx: &'a SizeContext<'c, R>,
    /// Cached powers, one per cohort.
    pub powers: &'a mut [SizePowers<R>],
}

impl<R: Real> Block for TwoCalls<'_, '_, R> {
    /// The competition index of the second call (for [`Crowns`]).
    type Output = R;
    #[inline(always)]
    fn run(self) -> R {
        let mut call = || {
            let index = competition(self.sp, self.cx.wood_density);
            correct(self.sp, self.cx, index, self.powers);
            index
        };
        call();
        call()
    }
}

/// The allometry of one cohort in one call of the size routine: the height model, the
/// cohort's parameters, its dbh (cm), the stand's competition index and the cohort's bias terms.
pub struct Allometry<'a, R> {
    /// Height and live-crown-length model.
    pub model: HeightModel,
    /// The cohort's parameters.
    pub p: &'a Parameters<R>,
    /// Diameter at breast height (cm).
    pub dbh: R,
    /// Stand competition index.
    pub competition: R,
    /// The cohort's bias terms.
    pub bias: &'a Bias<R>,
}

impl<R: Real> Allometry<'_, R> {
    /// Height (m).
    #[inline(always)]
    pub fn height(&self, pw: &mut SizePowers<R>) -> R {
        let (p, one) = (self.p, R::cst(1.0));
        match self.model {
            HeightModel::Power => {
                (p.aH * pw.pow(site::H_DBH, self.dbh, p.nHB) * pw.pow(site::H_C, self.competition, p.nHC))
                    * (one + self.bias.height_rel_bias)
            }
            HeightModel::Exponential => exponential_height(p.aH, p.nHB, p.nHC, self.dbh, self.competition),
        }
    }

    /// Live-crown length (m), before its cap at the height, with the stand's LAI `lai_total`
    /// and the cohort's relative height `height_rel`. A missing `aHL` (r3PG's NA, as in the
    /// vignette's Solling parameters) makes it NA whatever the rest: then nothing is computed.
    #[inline(always)]
    pub fn live_crown_length(&self, lai_total: R, height_rel: R, pw: &mut SizePowers<R>) -> R {
        let (p, one) = (self.p, R::cst(1.0));
        R::select_with(
            p.aHL.ne(p.aHL),
            #[inline(always)]
            || p.aHL,
            #[inline(always)]
            || match self.model {
                HeightModel::Power => {
                    (p.aHL
                        * pw.pow(site::LCL_DBH, self.dbh, p.nHLB)
                        * pw.pow(site::LCL_LAI, lai_total, p.nHLL)
                        * pw.pow(site::LCL_C, self.competition, p.nHLC)
                        * pw.pow(site::LCL_RH, height_rel, p.nHLrh))
                        * (one + self.bias.lcl_rel)
                }
                HeightModel::Exponential => exponential_height(p.aHL, p.nHLB, p.nHLC, self.dbh, self.competition),
            },
        )
    }

    /// Crown width (m) of a cohort of height `height` (m) and relative height `height_rel`;
    /// NA without computing where `aK` is missing (r3PG's NA).
    #[inline(always)]
    pub fn crown_width(&self, height: R, height_rel: R, pw: &mut SizePowers<R>) -> R {
        let (p, one) = (self.p, R::cst(1.0));
        R::select_with(
            p.aK.ne(p.aK),
            #[inline(always)]
            || p.aK,
            #[inline(always)]
            || {
                (p.aK
                    * pw.pow(site::CROWN_DBH, self.dbh, p.nKB)
                    * pw.pow(site::CROWN_H, height, p.nKH)
                    * pw.pow(site::CROWN_C, self.competition, p.nKC)
                    * pw.pow(site::CROWN_RH, height_rel, p.nKrh))
                    * (one + self.bias.crown_rel)
            },
        )
    }
}

/// `1.3 + a · e^(−nB/D) + nC · C · D` (height model 2), with `e^x` as r3PG's `pow(e, x)`.
#[inline(always)]
pub fn exponential_height<R: Real>(a: R, nb: R, nc: R, dbh: R, competition: R) -> R {
    R::cst(1.3) + a * R::cst(std::f64::consts::E).powf(-nb / dbh) + nc * competition * dbh
}

/// Initial height (before the first size correction): height model 1 without bias.
pub fn initial_height<R: Real>(model: HeightModel, p: &Parameters<R>, dbh: R, competition: R) -> R {
    match model {
        HeightModel::Power => p.aH * dbh.powf(p.nHB) * competition.powf(p.nHC),
        HeightModel::Exponential => exponential_height(p.aH, p.nHB, p.nHC, dbh, competition),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stirling_gamma_keeps_r3pg_error() {
        // Γ(1) = 1; r3PG's series gives about 1 − 5e−4
        let g = gamma_stirling(1.0_f64);
        assert!((g - 1.0).abs() > 4e-4 && (g - 1.0).abs() < 6e-4, "{g}");
        let g = gamma_stirling(3.0_f64);
        assert!((g - 2.0).abs() < 1e-4);
    }

    #[test]
    fn exact_gamma_to_double_precision() {
        let sqrt_pi = std::f64::consts::PI.sqrt();
        for (x, want) in [
            (1.0, 1.0),
            (2.0, 1.0),
            (1.5, sqrt_pi / 2.0),
            (0.5, sqrt_pi),
            (3.0, 2.0),
            (1.1, 0.951_350_769_866_873_2),
            (4.5, 11.631_728_396_567_45),
        ] {
            let g = gamma(x);
            assert!((g - want).abs() <= 1e-14 * want, "Γ({x}) = {g}, want {want}");
        }
    }

    #[test]
    fn power_bias_of_squares() {
        assert_eq!(power_bias(2.0, 0.1), 0.5 * 2.0 * 0.1f64 * 0.1);
        assert_eq!(clamp_half(0.7), 0.5);
        assert!(clamp_half(f64::NAN).is_nan());
    }
}
