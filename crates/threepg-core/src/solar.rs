//! Latitude-dependent monthly tables: day length (3-PGpjs, Sands & Landsberg 2002) and the
//! solar zenith angle used by the 3-PGmix light model (Forrester et al. 2014, with r3PG's
//! hemisphere convention, see `docs/r3pg-differences.md`).
//!
//! r3PG's gfortran build vectorises these 12-element tables and takes acos and atan from
//! glibc's vector math library; so do we ([`Real::acos_vector_libm`]).

use crate::constants::{pi, DAY_OF_YEAR};
use crate::corrections::Corrections;
use crate::real::Real;

/// Day length of each calendar month as a fraction of the day (0..1), at `lat` degrees.
///
/// sin δ = 0.4 sin(0.0172 (doy − 80)); cos H0 = −sin δ sin φ / (cos φ √(1 − sin² δ));
/// fraction = acos(cos H0)/π, 0 in polar night and 1 in polar day (π as r3PG's unless
/// `corrections` has D13).
pub fn day_length_fraction<R: Real>(lat: R, corrections: Corrections) -> [R; 12] {
    let pi = pi(corrections);
    let s_lat = (R::cst(pi) * lat / R::cst(180.0)).sin();
    let c_lat = (R::cst(pi) * lat / R::cst(180.0)).cos();
    std::array::from_fn(|m| {
        let sin_dec = R::cst(0.4) * R::cst(0.0172 * (DAY_OF_YEAR[m] - 80.0)).sin();
        let cos_h0 = -sin_dec * s_lat / (c_lat * (R::cst(1.0) - sin_dec.sq()).sqrt());
        let dl = cos_h0.acos_vector_libm() / R::cst(pi);
        let dl = dl.set_where(cos_h0.gt(R::cst(1.0)), R::cst(0.0));
        dl.set_where(cos_h0.lt(R::cst(-1.0)), R::cst(1.0))
    })
}

/// Solar zenith angle (degrees) of each calendar month at `lat`, as r3PG computes it.
///
/// The declination δ comes from Spencer's (1971) Fourier series; the angle is acos(cos(φ + δ))
/// (r3PG's sign, inherited from the 3-PGmix VBA version: D12), with the sign flipped in parts
/// of the year between the tropics. With [`Corrections::D12`] it is the noon zenith angle
/// acos(sin φ sin δ + cos φ cos δ) = |φ − δ| (the solar zenith at solar noon, e.g. Iqbal 1983,
/// "An Introduction to Solar Radiation", eq. 1.5.1 with hour angle 0), never negative.
pub fn solar_zenith_angle<R: Real>(lat: R, corrections: Corrections) -> [R; 12] {
    let pi = pi(corrections);
    let noon = corrections.has(Corrections::D12);
    let lat2 = lat.sq();
    let lat3 = lat.powf(R::cst(3.0));
    let second = R::cst(0.0018) * lat3 - R::cst(0.0031) * lat2 + R::cst(2.3826) * lat + R::cst(266.62);
    let first = R::cst(-0.0018) * lat3 + R::cst(0.0021) * lat2 - R::cst(2.3459) * lat + R::cst(80.097);
    let north_tropic = lat.ge(R::cst(0.0)) & lat.le(R::cst(23.4));
    let south_tropic = lat.ge(R::cst(-23.4)) & lat.lt(R::cst(0.0));
    let rad = R::cst(pi) / R::cst(180.0) * lat * R::cst(if noon { 1.0 } else { -1.0 });
    std::array::from_fn(|m| {
        let doy = R::cst(DAY_OF_YEAR[m]);
        let gamma = 2.0 * pi / 365.0 * (DAY_OF_YEAR[m] - 1.0);
        let decl = 0.006918 - (0.399912 * gamma.cos()) + 0.070257 * gamma.sin() - 0.006758 * (2.0 * gamma).cos()
            + 0.000907 * (2.0 * gamma).sin()
            - 0.002697 * (3.0 * gamma).cos()
            + 0.00148 * (3.0 * gamma).sin();
        let decl = R::cst(decl);
        let sza_prep = rad.sin() * decl.sin() + rad.cos() * decl.cos();
        let zenith = R::cst(180.0) / R::cst(pi)
            * ((-sza_prep / (-sza_prep * sza_prep + R::cst(1.0)).powf(R::cst(0.5))).atan_vector_libm()
                + R::cst(2.0 * 1f64.atan()));
        if noon {
            return zenith;
        }
        let flip_n = north_tropic & (doy.gt(second) | doy.lt(first));
        let flip_s = south_tropic & (doy.gt(first) & doy.lt(second));
        zenith.set_where(flip_n | flip_s, -zenith)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equator_has_half_days_and_poles_are_clamped() {
        let dl = day_length_fraction(0.0_f64, Corrections::NONE);
        for d in dl {
            assert!((d - 0.5).abs() < 1e-9); // r3PG's truncated π
        }
        assert!(day_length_fraction(0.0_f64, Corrections::D13).iter().all(|&d| (d - 0.5).abs() < 1e-15));
        let north = day_length_fraction(80.0_f64, Corrections::NONE);
        assert_eq!(north[11], 0.0); // polar night in December
        assert_eq!(north[5], 1.0); // polar day in June
    }

    #[test]
    fn zenith_angle_uses_r3pg_sign_convention() {
        // r3PG: acos(cos(lat + decl)); at 47.57 N in June (decl ≈ +23.3°) the angle is ≈ 70.9°.
        let z = solar_zenith_angle(47.57_f64, Corrections::NONE);
        assert!((z[5] - 70.9).abs() < 0.3, "{}", z[5]);
        assert!((z[11] - 24.3).abs() < 0.5, "{}", z[11]);
    }

    #[test]
    fn noon_zenith_angle_with_d12() {
        // |φ − δ|: at 47.57 N about 24.3° in June and 70.9° in December; at the equator the
        // declination itself, never negative (r3PG flips it between the tropics)
        let z = solar_zenith_angle(47.57_f64, Corrections::D12);
        assert!((z[5] - 24.3).abs() < 0.3, "{}", z[5]);
        assert!((z[11] - 70.9).abs() < 0.5, "{}", z[11]);
        let r3pg = solar_zenith_angle(15.0_f64, Corrections::NONE);
        let noon = solar_zenith_angle(15.0_f64, Corrections::D12);
        assert!(r3pg.iter().any(|&z| z < 0.0));
        assert!(noon.iter().all(|&z| z >= 0.0));
        assert!((noon[5] - (23.3 - 15.0)).abs() < 0.3, "{}", noon[5]); // June: sun 8° from the zenith
    }
}
