//! Constants as r3PG's Fortran core spells them (`md_decl_const.f95`).
//!
//! Some are deliberately not the exact mathematical constants: r3PG's π and ln 2 are truncated
//! to 10 and 9 digits, and its results depend on that in the last digits.
#![allow(clippy::approx_constant)]

use crate::corrections::Corrections;

/// π as r3PG writes it (relative error 1.3e-10).
pub const PI: f64 = 3.141592654;
/// ln 2 as r3PG writes it (relative error 6.3e-10).
pub const LN2: f64 = 0.693147181;
/// Rate of change of saturated vapour pressure with temperature at 20 °C (s/γ), dimensionless.
pub const E20: f64 = 2.2;
/// Maximum soil conductance, m/s.
pub const MAX_SOIL_COND: f64 = 0.0025;
/// Latent heat of vaporisation of water, J/kg.
pub const LAMBDA: f64 = 2460000.0;
/// Density of air, kg/m³.
pub const RHO_AIR: f64 = 1.2;
/// Conversion of VPD (mbar) to saturation deficit (kg/kg): 18/29/1000.
pub const VPD_CONV: f64 = 0.000622;
/// Day of the year taken as representative of each month.
pub const DAY_OF_YEAR: [f64; 12] = [15.0, 46.0, 74.0, 105.0, 135.0, 166.0, 196.0, 227.0, 258.0, 288.0, 319.0, 349.0];
/// Days in each month; February always has 28.
pub const DAYS_IN_MONTH: [f64; 12] = [31.0, 28.0, 31.0, 30.0, 31.0, 30.0, 31.0, 31.0, 30.0, 31.0, 30.0, 31.0];

/// Days in calendar month `m` (1..=12).
pub fn days_in_month(m: usize) -> f64 {
    DAYS_IN_MONTH[m - 1]
}

/// The calendar month before month `m` (1..=12), as the dormancy test sees it: r3PG's `m − 1`,
/// which is "month 0" for January; with [`Corrections::D11`] December (12).
#[inline(always)]
pub fn previous_month(m: usize, corrections: Corrections) -> usize {
    if m == 1 && corrections.has(Corrections::D11) {
        12
    } else {
        m - 1
    }
}

/// π: r3PG's [`PI`], or with [`Corrections::D13`] the double nearest π.
#[inline(always)]
pub fn pi(corrections: Corrections) -> f64 {
    if corrections.has(Corrections::D13) {
        std::f64::consts::PI
    } else {
        PI
    }
}

/// ln 2: r3PG's [`LN2`], or with [`Corrections::D13`] the double nearest ln 2.
#[inline(always)]
pub fn ln2(corrections: Corrections) -> f64 {
    if corrections.has(Corrections::D13) {
        std::f64::consts::LN_2
    } else {
        LN2
    }
}

/// e as the base of the 3-PGmix layer light's `pow`: r3PG's [`E_LIGHT`], or with
/// [`Corrections::D13`] the double nearest e.
#[inline(always)]
pub fn e_light(corrections: Corrections) -> f64 {
    if corrections.has(Corrections::D13) {
        std::f64::consts::E
    } else {
        E_LIGHT
    }
}

/// e as r3PG's 3-PGmix light model writes it, as the base of a `pow` (4.9e-15 above the double
/// nearest e).
pub const E_LIGHT: f64 = 2.71828182845905;
/// e as r3PG's Stirling series for Γ writes it.
pub const E_GAMMA: f64 = 2.718282;
