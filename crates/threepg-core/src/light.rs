//! Light interception: 3-PGpjs Beer's law with a canopy-cover ramp (Sands & Landsberg 2002) and
//! the 3-PGmix canopy-layer model (Forrester et al. 2014, For. Ecosyst. 1:17).

use crate::catalogue::Parameters;
use crate::constants::{days_in_month, e_light, pi};
use crate::corrections::Corrections;
use crate::real::{Mask, Real};
use crate::state::Cohort;

/// 3-PGpjs light for one species: returns (canopy cover, APAR in MJ m⁻² month⁻¹).
///
/// cover = (age + 0.01)/fullCanAge before canopy closure, else 1;
/// APAR = R · days · (1 − exp(−k · LAI / cover)) · cover.
#[inline(always)]
pub fn pjs<R: Real>(age_m: f64, p: &Parameters<R>, lai: R, srad: R, days: R) -> (R, R) {
    let age_m = R::cst(age_m);
    let open = p.fullCanAge.gt(R::cst(0.0)) & age_m.lt(p.fullCanAge);
    let cover = R::select(open, (age_m + R::cst(0.01)) / p.fullCanAge, R::cst(1.0));
    let intercepted = R::cst(1.0) - (-(p.k * lai / cover)).exp();
    let rad = srad * days;
    (cover, rad * intercepted * cover)
}

/// The radiation (MJ m⁻² d⁻¹) and day count that the 3-PGpjs light of species `s` (0-based)
/// uses in output row `r`, calendar month `month`.
///
/// r3PG passes one month's radiation and days where arrays over species are expected
/// (Fortran sequence association, D1): species `s` reads the values `s` rows (months) later,
/// and past the end of the tables 0 (what its build holds there). With
/// [`Corrections::D1`] every species reads the current month's values, as the one stand of
/// 3-PGpjs does (Sands & Landsberg 2002: APAR = Q · days · …, of the month simulated).
#[inline(always)]
pub fn pjs_month_radiation<R: Real>(srad: &[R], r: usize, month: usize, s: usize, corrections: Corrections) -> (R, R) {
    let zero = R::cst(0.0);
    let s = if corrections.has(Corrections::D1) { 0 } else { s };
    let rad = srad.get(r + s).copied().unwrap_or(zero);
    let days = if month + s <= 12 { R::cst(days_in_month(month + s)) } else { zero };
    (rad, days)
}

/// Crown surface area (m²) and volume (m³) of a crown of width `w` and length `l` for r3PG's
/// crown shapes (1 cone, 2 ellipsoid, 3 half-ellipsoid, 4 rectangular; other codes: 0).
/// The ellipsoid surfaces use Thomsen's approximation with p = 1.6075; π is r3PG's truncated
/// value unless `corrections` has D13.
#[inline(always)]
pub fn crown_geometry<R: Real>(shape: R, w: R, l: R, corrections: Corrections) -> (R, R) {
    let c = R::cst;
    let pi = c(pi(corrections));
    let p = c(1.6075);
    let half_w = w / c(2.0);
    // Thomsen's ellipsoid surface with semi-axes (half_w, half_w, b)
    let ellipsoid_part = |b: R| {
        let hw_p = half_w.powf(p);
        let b_p = b.powf(p);
        c(4.0) * pi * ((hw_p * hw_p + hw_p * b_p + hw_p * b_p) / c(3.0)).powf(c(1.0) / p)
    };
    let cone = || (pi * half_w.sq() + pi * w / c(2.0) * (half_w.sq() + l.sq()).powf(c(0.5)), pi * w * w * l / c(12.0));
    let ellipsoid = || (ellipsoid_part(l / c(2.0)), pi * w * w * l * c(4.0) / c(24.0));
    let half_ellipsoid = || (pi * half_w.sq() + ellipsoid_part(l) / c(2.0), pi * w * w * l * c(4.0) / c(24.0));
    let rectangular = || (w * w * c(2.0) + w * l * c(4.0), w * w * l);
    // lane-wise choice between two shapes, computing a shape only when some lane has it
    let pair = |m: R::Mask, a: &dyn Fn() -> (R, R), b: &dyn Fn() -> (R, R)| {
        if m.all() {
            a()
        } else if !m.any() {
            b()
        } else {
            let ((a1, a2), (b1, b2)) = (a(), b());
            (R::select(m, a1, b1), R::select(m, a2, b2))
        }
    };
    let none = || (c(0.0), c(0.0));
    let rect_or_none = || pair(shape.eq(c(4.0)), &rectangular, &none);
    let half_or_rest = || pair(shape.eq(c(3.0)), &half_ellipsoid, &rect_or_none);
    let ell_or_rest = || pair(shape.eq(c(2.0)), &ellipsoid, &half_or_rest);
    pair(shape.eq(c(1.0)), &cone, &ell_or_rest)
}

/// Canopy layers of r3PG's `f_get_layer`: crowns (from base `hb` to top `h`) that overlap,
/// directly or through others, form one layer; layer 1 is the tallest. Returns the layer of
/// each species, as a number.
///
/// Reproduces r3PG's selection sort (first minimum, with swaps) so that ties between a crown
/// base and a crown top resolve as r3PG resolves them.
#[inline(always)]
pub fn layers<R: Real>(h: &[R], hb: &[R]) -> Vec<R> {
    let n = h.len();
    let c = R::cst;
    // values and their original index (1..2n; bases first), sorted ascending
    let mut x: Vec<R> = hb.iter().chain(h.iter()).copied().collect();
    let mut id: Vec<R> = (1..=2 * n).map(|i| c(i as f64)).collect();
    for i in 0..2 * n - 1 {
        // minloc over x[i..]: the first minimum
        let mut xmin = x[i];
        let mut imin = c(i as f64);
        for (j, &xj) in x.iter().enumerate().skip(i + 1) {
            let smaller = xj.lt(xmin);
            xmin = R::select(smaller, xj, xmin);
            imin = R::select(smaller, c(j as f64), imin);
        }
        // swap positions i and imin
        let (xi, idi) = (x[i], id[i]);
        let mut new_idi = idi;
        for j in i + 1..2 * n {
            let here = imin.eq(c(j as f64));
            new_idi = R::select(here, id[j], new_idi);
            x[j] = R::select(here, xi, x[j]);
            id[j] = R::select(here, idi, id[j]);
        }
        x[i] = xmin;
        id[i] = new_idi;
    }
    // +1 at a crown base, −1 at a crown top; a layer closes where the running sum is 0.
    let mut running = c(0.0);
    let mut closes = Vec::with_capacity(2 * n);
    for &i in &id {
        let base = i.le(c(n as f64));
        running += R::select(base, c(1.0), c(-1.0));
        closes.push(running.eq(c(0.0)));
    }
    // each species: 1 + number of layer tops below its height (the last closure is the top)
    let mut layer: Vec<R> = h
        .iter()
        .map(|&hs| {
            let mut l = c(1.0);
            for p in 0..2 * n - 1 {
                l += R::select(closes[p] & hs.gt(x[p]), c(1.0), c(0.0));
            }
            l
        })
        .collect();
    let top = layer.iter().skip(1).fold(layer[0], |m, &l| m.max(l));
    for l in layer.iter_mut() {
        *l = top - *l + c(1.0);
    }
    layer
}

/// Sum of `x` over the species of each species' layer (r3PG's `f_get_layer_sum`).
#[inline(always)]
fn layer_sum<R: Real>(x: &[R], layer: &[R]) -> Vec<R> {
    layer
        .iter()
        .map(|&ls| x.iter().zip(layer).fold(R::cst(0.0), |s, (&xj, &lj)| s + R::select(lj.eq(ls), xj, R::cst(0.0))))
        .collect()
}

/// 3-PGmix light for the whole stand: sets layer_id, lai_sa_ratio, canopy_vol_frac, lambda_v,
/// lambda_h, apar, fi and lai_above of every cohort.
///
/// `zenith` is the month's solar zenith angle in degrees, `srad` the radiation
/// (MJ m⁻² d⁻¹) and `days` the days of the month; `corrections` (D13) chooses the constants.
#[inline(always)]
pub fn mix<R: Real>(
    sp: &mut [Cohort<R>],
    pars: &[&Parameters<R>],
    srad: R,
    zenith: R,
    days: R,
    corrections: Corrections,
) {
    let n = sp.len();
    let c = R::cst;
    let zero = c(0.0);
    let leafy: Vec<R::Mask> = sp.iter().map(|s| s.lai.gt(zero)).collect();
    let no_lai: Vec<R::Mask> = sp.iter().map(|s| s.lai.eq(zero)).collect();
    let h: Vec<R> = sp.iter().map(|s| s.height).collect();
    let hb: Vec<R> = sp.iter().map(|s| s.height - s.crown_length).collect();
    let hmid: Vec<R> = sp.iter().map(|s| s.height - s.crown_length / c(2.0)).collect();

    let mut crown_sa = vec![zero; n];
    let mut crown_vol = vec![zero; n];
    for i in 0..n {
        let (sa, v) = crown_geometry(pars[i].crownshape.trunc(), sp[i].crown_width, sp[i].crown_length, corrections);
        crown_sa[i] = sa.or_zero(leafy[i]);
        crown_vol[i] = v.or_zero(leafy[i]);
        let ratio = sp[i].lai * c(10000.0) / sp[i].stems_n / crown_sa[i];
        sp[i].lai_sa_ratio = ratio.set_where(no_lai[i], zero);
    }

    let layer = layers(&h, &hb);
    let n_layers = layer.iter().skip(1).fold(layer[0], |m, &l| m.max(l));

    // tallest top and lowest crown base of the leafy members of each layer
    let mut h_max_l = vec![zero; n];
    let mut hb_min_l = vec![zero; n];
    for i in 0..n {
        let mut hmax = c(-f64::MAX);
        let mut hbmin = c(f64::MAX);
        for j in 0..n {
            let member = layer[j].eq(layer[i]) & !no_lai[j];
            hmax = R::select(member & h[j].gt(hmax), h[j], hmax);
            hbmin = R::select(member & hb[j].lt(hbmin), hb[j], hbmin);
        }
        h_max_l[i] = hmax;
        hb_min_l[i] = hbmin;
    }

    let cvf: Vec<R> =
        (0..n).map(|i| crown_vol[i] * sp[i].stems_n / ((h_max_l[i] - hb_min_l[i]) * c(10000.0))).collect();
    let cvf = layer_sum(&cvf, &layer);
    let ratio_mid: Vec<R> = (0..n).map(|i| hmid[i] / (hb_min_l[i] + (h_max_l[i] - hb_min_l[i]) / c(2.0))).collect();
    let kl: Vec<R> = (0..n).map(|i| pars[i].k * sp[i].lai).collect();
    let kl_l = layer_sum(&kl, &layer);

    let lambda_v: Vec<R> = (0..n)
        .map(|i| {
            let (k, lai, r) = (pars[i].k, sp[i].lai, ratio_mid[i]);
            let v =
                c(0.012306) + c(0.2366090) * k * lai / kl_l[i] + c(0.029118) * r + c(0.608381) * k * lai / kl_l[i] * r;
            v.set_where(no_lai[i], zero)
        })
        .collect();
    let lambda_v_l = layer_sum(&lambda_v, &layer);
    let kls: Vec<R> = (0..n).map(|i| pars[i].k * sp[i].lai_sa_ratio * pars[i].k * sp[i].lai / kl_l[i]).collect();
    let kls = layer_sum(&kls, &layer);

    let low_sun = zenith.gt(c(30.0));
    let sun_term = c(0.00097) * c(1.08259).powf(zenith);
    for i in 0..n {
        let lv = R::select(lambda_v_l[i].ne(zero), lambda_v[i] / lambda_v_l[i], lambda_v[i]);
        let kls_i = kls[i].set_where(kls[i].gt(c(1.0)), c(1.0));
        let tenth = c(0.1).powf(cvf[i]);
        let mut lh = c(0.8285) + ((c(1.09498) - c(0.781928) * kls_i) * tenth) - c(0.6714096) * tenth;
        lh = R::select(low_sun, lh + sun_term, lh);
        sp[i].lambda_v = lv;
        sp[i].lambda_h = lh.set_where(no_lai[i], zero);
        sp[i].canopy_vol_frac = cvf[i];
        sp[i].layer_id = layer[i];
    }

    // radiation passes down the layers, tallest first
    let mut rad = srad * days;
    let mut apar_l = vec![zero; n];
    let e = c(e_light(corrections));
    for l in 1..=n {
        let lf = c(l as f64);
        let active = lf.le(n_layers);
        if !active.any() {
            break;
        }
        let mut absorbed = c(-f64::MAX);
        for i in 0..n {
            let in_layer = layer[i].eq(lf);
            let a = rad * (c(1.0) - e.powf(-kl_l[i]));
            apar_l[i] = R::select(in_layer, a, apar_l[i]);
            absorbed = R::select(in_layer & apar_l[i].gt(absorbed), apar_l[i], absorbed);
        }
        rad = R::select(active, rad - absorbed, rad);
    }

    for i in 0..n {
        sp[i].apar = apar_l[i] * sp[i].lambda_h * sp[i].lambda_v;
        sp[i].fi = sp[i].apar / (srad * days);
    }

    // LAI above each species: all layers above, plus the part of its own layer above its mid-crown
    for i in 0..n {
        let mut above = zero;
        let mut own = zero;
        for j in 0..n {
            above += R::select(layer[j].lt(layer[i]), sp[j].lai, zero);
            own += R::select(layer[j].eq(layer[i]), sp[j].lai, zero);
        }
        let r = ratio_mid[i];
        sp[i].lai_above = R::select(r.lt(c(0.9999999999999)), above + own * (c(1.0) - r), above);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overlapping_crowns_share_a_layer() {
        // species 0: 10..20 m, species 1: 15..25 m overlap; species 2: 2..5 m below both
        let l = layers(&[20.0, 25.0, 5.0], &[10.0, 15.0, 2.0]);
        assert_eq!(l, vec![1.0, 1.0, 2.0]);
        let l = layers(&[20.0, 8.0], &[10.0, 1.0]);
        assert_eq!(l, vec![1.0, 2.0]);
        // a crown base exactly at the other's top: the base sorts first and the layers merge
        let l = layers(&[20.0, 10.0], &[10.0, 1.0]);
        assert_eq!(l, vec![1.0, 1.0]);
    }

    #[test]
    fn crown_shapes_match_hand_values() {
        use crate::constants::PI;
        let none = Corrections::NONE;
        let (sa, v) = crown_geometry(4.0, 2.0, 3.0, none);
        assert_eq!((sa, v), (2.0 * 2.0 * 2.0 + 2.0 * 3.0 * 4.0, 12.0));
        let (sa, v) = crown_geometry(1.0, 2.0, 3.0, none);
        assert!((sa - (PI + PI * 10f64.sqrt())).abs() < 1e-12);
        assert!((v - PI * 12.0 / 12.0).abs() < 1e-12);
        assert_eq!(crown_geometry(7.0, 2.0, 3.0, none), (0.0, 0.0));
        // D13: the exact π, r3PG's differs from it by 1.3e-10 relative
        let (_, v) = crown_geometry(1.0, 2.0, 3.0, Corrections::D13);
        assert_eq!(v, std::f64::consts::PI * 4.0 * 3.0 / 12.0);
    }

    #[test]
    fn pjs_light_closed_canopy_is_beer_law() {
        let mut p = Parameters::defaults();
        p.k = 0.5;
        p.fullCanAge = 0.0;
        let (cover, apar) = pjs(10.0, &p, 4.0, 10.0, 30.0);
        assert_eq!(cover, 1.0);
        assert!((apar - 300.0 * (1.0 - (-2.0f64).exp())).abs() < 1e-12);
    }
}
