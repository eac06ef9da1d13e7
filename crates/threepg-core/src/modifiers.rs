//! Growth modifiers and age curves (Landsberg & Waring 1997; Sands & Landsberg 2002;
//! Forrester & Tang 2016), written with r3PG's operation order.
//!
//! All modifiers are dimensionless, 0..1 except where noted.

use crate::catalogue::Parameters;
use crate::constants::ln2;
use crate::corrections::Corrections;
use crate::real::Real;

/// The generic age curve `gx + (g0 − gx) · exp(−ln2 · (x/tg)^n)`, or `gx` when `tg = 0`
/// (ln 2 truncated as r3PG's unless `corrections` has D13).
///
/// Used for SLA (n = 2), branch+bark fraction and wood density (n = 1) and the stress
/// mortality rate gammaN (n = ngammaN).
#[inline(always)]
pub fn age_curve<R: Real>(x: R, g0: R, gx: R, tg: R, n: R, corrections: Corrections) -> R {
    let ln2 = R::cst(ln2(corrections));
    R::select_with(
        tg.ne(R::cst(0.0)),
        #[inline(always)]
        || gx + (g0 - gx) * (-(ln2 * (x / tg).powf(n))).exp(),
        #[inline(always)]
        || gx,
    )
}

/// Monthly litterfall rate gammaF (1/month) at age `x` (years):
/// `γ1 γ0 / (γ0 + (γ1 − γ0) e^(−k x))` with `k = 12 ln(1 + γ1/γ0)/tgammaF`; constant γ1 when
/// `tgammaF · γ1 = 0`.
#[inline(always)]
pub fn litterfall_rate<R: Real>(x: R, f1: R, f0: R, tg: R) -> R {
    R::select_with(
        (tg * f1).eq(R::cst(0.0)),
        #[inline(always)]
        || f1,
        #[inline(always)]
        || {
            let kg = R::cst(12.0) * (R::cst(1.0) + f1 / f0).ln() / tg;
            f1 * f0 / (f0 + (f1 - f0) * (-kg * x).exp())
        },
    )
}

/// Cardinal-temperature response `((T−Tmin)/(Topt−Tmin)) ((Tmax−T)/(Tmax−Topt))^((Tmax−Topt)/(Topt−Tmin))`,
/// 0 outside (Tmin, Tmax). Used for f_tmp (T = mean temperature) and f_tmp_gc (T = (Tav+Tmax)/2).
#[inline(always)]
pub fn temperature<R: Real>(t: R, tmin: R, topt: R, tmax: R) -> R {
    let v = ((t - tmin) / (topt - tmin)) * ((tmax - t) / (tmax - topt)).powf((tmax - topt) / (topt - tmin));
    v.set_where(t.le(tmin) | t.ge(tmax), R::cst(0.0))
}

/// Frost modifier `1 − kF · frost_days / days_in_month` (Landsberg & Waring 1997). r3PG has no
/// floor, so kF > 1 can make it negative (D7); with [`Corrections::D7`] it is
/// `max(0, 1 − kF · frost_days / days)`, in 0..1 as every growth modifier of 3-PG
/// (Landsberg & Waring 1997: "modifiers … vary between 0 and 1").
#[inline(always)]
pub fn frost<R: Real>(kf: R, frost_days: R, days: R, corrections: Corrections) -> R {
    let f = R::cst(1.0) - kf * (frost_days / days);
    if corrections.has(Corrections::D7) {
        f.set_where(f.lt(R::cst(0.0)), R::cst(0.0))
    } else {
        f
    }
}

/// CO2 modifiers of canopy quantum efficiency and of conductance (Almeida et al. 2007), with
/// `fCalphax = fCalpha700/(2 − fCalpha700)` and `fCg0 = fCg700/(2 fCg700 − 1)`.
/// Both are 1 at 350 ppm.
#[inline(always)]
pub fn co2<R: Real>(co2: R, f_calphax: R, f_cg0: R) -> (R, R) {
    let f_calpha = f_calphax * co2 / (R::cst(350.0) * (f_calphax - R::cst(1.0)) + co2);
    let f_cg = f_cg0 / (R::cst(1.0) + (f_cg0 - R::cst(1.0)) * co2 / R::cst(350.0));
    (f_calpha, f_cg)
}

/// Age modifier `1/(1 + ((age/MaxAge)/rAge)^nAge)`, 1 when nAge = 0.
#[inline(always)]
pub fn age<R: Real>(age_m: R, p: &Parameters<R>) -> R {
    R::select_with(
        p.nAge.eq(R::cst(0.0)),
        #[inline(always)]
        || R::cst(1.0),
        #[inline(always)]
        || R::cst(1.0) / (R::cst(1.0) + ((age_m / p.MaxAge) / p.rAge).powf(p.nAge)),
    )
}

/// Vapour-pressure-deficit modifier `exp(−CoeffCond · VPD)`.
#[inline(always)]
pub fn vpd<R: Real>(coeff_cond: R, vpd: R) -> R {
    (-coeff_cond * vpd).exp()
}

/// Soil-water modifier `1/(1 + ((1 − ASW/ASWmax)/SWconst)^SWpower)`.
#[inline(always)]
pub fn soil_water<R: Real>(asw: R, asw_max: R, sw_const: R, sw_power: R) -> R {
    R::cst(1.0) / (R::cst(1.0) + ((R::cst(1.0) - asw / asw_max) / sw_const).powf(sw_power))
}

/// Nutrition modifier `1 − (1 − fN0)(1 − FR)^fNn`, 1 when fNn = 0.
#[inline(always)]
pub fn nutrition<R: Real>(fertility: R, fn0: R, fnn: R) -> R {
    R::select_with(
        fnn.eq(R::cst(0.0)),
        #[inline(always)]
        || R::cst(1.0),
        #[inline(always)]
        || R::cst(1.0) - (R::cst(1.0) - fn0) * (R::cst(1.0) - fertility).powf(fnn),
    )
}

/// SWconst and SWpower of the site's soil class: the texture classes 1..4 use
/// 0.8 − 0.1·class and 11 − 2·class; class −1 the species parameters; class 0 switches the
/// modifier (almost) off with SWconst = 999.
#[inline(always)]
pub fn soil_class_constants<R: Real>(soil_class: i32, p: &Parameters<R>) -> (R, R) {
    let c = soil_class as f64;
    if soil_class > 0 {
        (R::cst(0.8 - 0.10 * c), R::cst(11.0 - 2.0 * c))
    } else if soil_class < 0 {
        (p.SWconst, p.SWpower)
    } else {
        (R::cst(999.0), p.SWpower)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temperature_response_peaks_at_topt_and_vanishes_outside() {
        assert!((temperature(16.0, 8.5, 16.0, 40.0) - 1.0).abs() < 1e-15);
        assert_eq!(temperature(8.5, 8.5, 16.0, 40.0), 0.0);
        assert_eq!(temperature(45.0_f64, 8.5, 16.0, 40.0), 0.0); // NaN from pow is masked
        let mid = temperature(12.0, 8.5, 16.0, 40.0);
        // hand value: (3.5/7.5) * (28/24)^(24/7.5)
        assert!((mid - 3.5 / 7.5 * (28.0_f64 / 24.0).powf(24.0 / 7.5)).abs() < 1e-15);
    }

    #[test]
    fn co2_modifiers_are_one_at_350_and_parameters_at_700() {
        let (fa, fg) = (1.4 / (2.0 - 1.4), 0.7 / (2.0 * 0.7 - 1.0));
        let (a, g) = co2(350.0, fa, fg);
        assert!((a - 1.0).abs() < 1e-15 && (g - 1.0).abs() < 1e-15);
        let (a, g) = co2(700.0, fa, fg);
        assert!((a - 1.4).abs() < 1e-14 && (g - 0.7).abs() < 1e-14);
    }

    #[test]
    fn age_curve_halfway_and_switch() {
        // SLA at tSLA is the mean of SLA0 and SLA1 (to r3PG's truncated ln 2).
        let v = age_curve(2.5, 11.0, 4.0, 2.5, 2.0, Corrections::NONE);
        assert!((v - 7.5).abs() < 1e-8 && v != 7.5);
        // with the exact ln 2 (D13), to the last bits
        assert!((age_curve(2.5, 11.0, 4.0, 2.5, 2.0, Corrections::D13) - 7.5).abs() < 1e-14);
        assert_eq!(age_curve(2.5, 11.0, 4.0, 0.0, 2.0, Corrections::NONE), 4.0);
    }

    #[test]
    fn litterfall_rate_limits() {
        let young = litterfall_rate(0.0, 0.027, 0.001, 12.0);
        assert!((young - 0.001).abs() < 1e-15);
        let old = litterfall_rate(100.0, 0.027, 0.001, 12.0);
        assert!((old - 0.027).abs() < 1e-9);
        assert_eq!(litterfall_rate(5.0, 0.027, 0.001, 0.0), 0.027);
    }

    #[test]
    fn soil_water_and_nutrition() {
        assert_eq!(soil_water(100.0, 100.0, 0.7, 9.0), 1.0);
        assert!((soil_water(30.0, 100.0, 0.7, 9.0) - 0.5).abs() < 1e-15);
        assert_eq!(nutrition(0.3, 0.5, 0.0), 1.0);
        assert!((nutrition(0.5, 0.5, 1.0) - 0.75).abs() < 1e-15);
        assert_eq!(frost(0.5, 14.0, 28.0, Corrections::NONE), 0.75);
        assert_eq!(frost(3.0, 14.0, 28.0, Corrections::NONE), -0.5);
        assert_eq!(frost(3.0, 14.0, 28.0, Corrections::D7), 0.0);
        assert_eq!(frost(0.5, 14.0, 28.0, Corrections::D7), 0.75);
    }
}
