//! Water balance: canopy conductance, Penman–Monteith transpiration (3-PGpjs, Sands & Landsberg
//! 2002; 3-PGmix with within-canopy aerodynamic resistance and soil evaporation, Forrester &
//! Tang 2016), rainfall interception and the soil-water bucket.
//!
//! Water fluxes in mm/month (= kg m⁻² month⁻¹); conductances in m/s.

use crate::catalogue::Parameters;
use crate::constants::{ln2, E20, LAMBDA, MAX_SOIL_COND, RHO_AIR, VPD_CONV};
use crate::corrections::Corrections;
use crate::real::Real;
use crate::state::{Cohort, MonthTables, Water};

/// Within-canopy aerodynamic resistance (s/m) of each cohort (3-PGmix):
/// `1/BL + (5 ΣLAI − 1/BL) exp(−ln2 (H/(Hmax/2))²)`, `1/BL` for the tallest, 0 without leaves
/// (ln 2 as r3PG's unless `corrections` has D13).
#[inline(always)]
pub fn aero_resistance<R: Real>(sp: &mut [Cohort<R>], pars: &[&Parameters<R>], corrections: Corrections) {
    let c = R::cst;
    let zero = c(0.0);
    let ln2 = c(ln2(corrections));
    let mut h_max = c(-f64::MAX);
    for s in sp.iter() {
        h_max = R::select(s.lai.gt(zero) & s.height.gt(h_max), s.height, h_max);
    }
    let lai_sum = sp.iter().fold(zero, |a, s| a + s.lai);
    for (s, p) in sp.iter_mut().zip(pars) {
        let inv_bl = c(1.0) / p.BLcond;
        // the tallest cohort (every cohort of a one-species stand) skips the exponential
        let r = R::select_with(
            s.height.eq(h_max),
            #[inline(always)]
            || inv_bl,
            #[inline(always)]
            || inv_bl + (c(5.0) * lai_sum - inv_bl) * (-(ln2 * (s.height / (h_max / c(2.0))).sq())).exp(),
        );
        s.aero_resist = r.set_where(s.lai.eq(zero), zero);
    }
}

/// Canopy conductance of each cohort: the stand's gC (MaxCond, reduced linearly below LAIgcx),
/// shared by LAI proportion and scaled by f_phys and the month's f_tmp_gc and f_cg. Returns
/// ΣLAI; the LAI shares go into `shares`.
#[inline(always)]
pub fn canopy_conductance<R: Real>(
    sp: &mut [Cohort<R>],
    pars: &[&Parameters<R>],
    tables: &[MonthTables<R>],
    shares: &mut Vec<R>,
) -> R {
    let zero = R::cst(0.0);
    let lai_total = sp.iter().fold(zero, |a, s| a + s.lai);
    shares.clear();
    for (i, (s, p)) in sp.iter_mut().zip(pars).enumerate() {
        let share = (s.lai / lai_total).set_where(lai_total.eq(zero), zero);
        let g_low = p.MinCond + (p.MaxCond - p.MinCond) * lai_total / p.LAIgcx;
        let gc = R::select(lai_total.le(p.LAIgcx), g_low, p.MaxCond);
        s.conduct_canopy = gc * share * s.f_phys * tables[i].f_tmp_gc * tables[i].f_cg;
        shares.push(share);
    }
    lai_total
}

/// Daytime net radiation (W/m²) from solar radiation `srad` (MJ m⁻² d⁻¹) and day length `dl` (s).
#[inline(always)]
fn net_radiation<R: Real>(qa: R, qb: R, srad: R, dl: R) -> R {
    qa + qb * (srad * R::cst(1e6) / dl)
}

/// Penman–Monteith in r3PG's form: `days · g · (e20 Rn + defterm) / div / λ · DL`.
#[inline(always)]
fn penman_monteith<R: Real>(days: R, g: R, rn: R, def_term: R, div: R, dl: R) -> R {
    days * g * (R::cst(E20) * rn + def_term) / div / R::cst(LAMBDA) * dl
}

/// 3-PGpjs transpiration with boundary-layer conductance BLcond, clamped at 0; 0 for every
/// cohort when ΣVPD = 0.
#[inline(always)]
pub fn transpiration_pjs<R: Real>(sp: &mut [Cohort<R>], pars: &[&Parameters<R>], srad: R, dl: R, days: R) {
    let zero = R::cst(0.0);
    let vpd_sum = sp.iter().fold(zero, |a, s| a + s.vpd_sp);
    let none = vpd_sum.eq(zero);
    for (s, p) in sp.iter_mut().zip(pars) {
        let rn = net_radiation(p.Qa, p.Qb, srad, dl);
        let def_term = R::cst(RHO_AIR) * R::cst(LAMBDA) * (R::cst(VPD_CONV) * s.vpd_sp) * p.BLcond;
        let div = s.conduct_canopy * (R::cst(1.0) + R::cst(E20)) + p.BLcond;
        let t = penman_monteith(days, s.conduct_canopy, rn, def_term, div, dl);
        s.transp_veg = R::select(none, zero, zero.max(t));
    }
}

/// 3-PGmix transpiration (net radiation shared by fi, aerodynamic resistance per cohort, no
/// clamp) and soil evaporation (resistance 5 ΣLAI; r3PG uses the first species' Qa and Qb).
/// Returns the soil evaporation. `corrections` (D13) chooses ln 2.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn transpiration_mix<R: Real>(
    sp: &mut [Cohort<R>],
    pars: &[&Parameters<R>],
    srad: R,
    vpd_day: R,
    dl: R,
    days: R,
    conduct_soil: R,
    corrections: Corrections,
) -> R {
    let c = R::cst;
    let zero = c(0.0);
    let lai_total = sp.iter().fold(zero, |a, s| a + s.lai);
    let none = lai_total.eq(zero);
    for (s, p) in sp.iter_mut().zip(pars) {
        let rn = net_radiation(p.Qa, p.Qb, srad, dl) * s.fi;
        let def_term = c(RHO_AIR) * c(LAMBDA) * (c(VPD_CONV) * s.vpd_sp) / s.aero_resist;
        let div = s.conduct_canopy * (c(1.0) + c(E20)) + c(1.0) / s.aero_resist;
        let t = penman_monteith(days, s.conduct_canopy, rn, def_term, div, dl).set_where(s.lai.eq(zero), zero);
        s.transp_veg = R::select(none, zero, t);
    }
    let vpd_soil = vpd_day * (lai_total * (-c(ln2(corrections))) / c(5.0)).exp();
    let leafy = lai_total.gt(zero);
    let def_open = c(RHO_AIR) * c(LAMBDA) * (c(VPD_CONV) * vpd_soil);
    let def_so = R::select(leafy, def_open / (c(5.0) * lai_total), def_open);
    let div_so = conduct_soil * (c(1.0) + c(E20)) + R::select(leafy, c(1.0) / (c(5.0) * lai_total), c(1.0));
    let fi_sum = sp.iter().fold(zero, |a, s| a + s.fi);
    let rn_so = net_radiation(pars[0].Qa, pars[0].Qb, srad, dl) * (c(1.0) - fi_sum);
    penman_monteith(days, conduct_soil, rn_so, def_so, div_so, dl)
}

/// Rainfall interception of each cohort: MaxIntcptn · min(1, ΣLAI/LAImaxIntcptn) · LAI share
/// when LAImaxIntcptn > 0, else the constant fraction MaxIntcptn. Returns the total (mm).
///
/// r3PG's constant fraction is not weighted by the LAI share (D3), so n species intercept n
/// times MaxIntcptn. With [`Corrections::D3`] it is `MaxIntcptn · LAI share`: the limit of the
/// LAI-dependent form as LAImaxIntcptn → 0⁺ (3-PGpjs, Sands & Landsberg 2002, for one species;
/// the share as 3-PGmix, Forrester & Tang 2016, weights it), so a stand intercepts at most
/// MaxIntcptn and a leafless cohort nothing.
#[inline(always)]
pub fn interception<R: Real>(
    sp: &mut [Cohort<R>],
    pars: &[&Parameters<R>],
    prcp: R,
    lai_total: R,
    shares: &[R],
    corrections: Corrections,
) -> R {
    let zero = R::cst(0.0);
    let mut total = zero;
    let weighted = corrections.has(Corrections::D3);
    for (i, (s, p)) in sp.iter_mut().zip(pars).enumerate() {
        let by_lai = p.MaxIntcptn * R::cst(1.0).min(lai_total / p.LAImaxIntcptn) * shares[i];
        let constant = if weighted { p.MaxIntcptn * shares[i] } else { p.MaxIntcptn };
        s.prcp_interc_fract = R::select(p.LAImaxIntcptn.gt(zero), by_lai, constant);
        s.prcp_interc = prcp * s.prcp_interc_fract;
        total += s.prcp_interc;
    }
    total
}

/// The soil-water bucket: adds rain, removes evapotranspiration (at most what is there) and
/// drainage above ASWmax, refills to ASWmin ("supplemental irrigation"). Sets ASW,
/// evapo_transp, prcp_runoff, irrig_supl and f_transp_scale (ET / demand, 1 without demand).
#[inline(always)]
pub fn bucket<R: Real>(w: &mut Water<R>, prcp: R, transp_total: R, interc_total: R, asw_min: R, asw_max: R) {
    let zero = R::cst(0.0);
    let demand = transp_total + interc_total;
    let asw = w.asw + prcp;
    let et = asw.min(demand);
    let excess = (asw - et - asw_max).max(zero);
    let asw = asw - et - excess;
    let dry = asw.lt(asw_min);
    w.irrig_supl = R::select(dry, asw_min - asw, w.irrig_supl);
    w.asw = R::select(dry, asw_min, asw);
    w.evapo_transp = et;
    w.prcp_runoff = excess;
    w.f_transp_scale = R::select(demand.eq(zero), R::cst(1.0), et / demand);
}

/// Soil conductance `MaxSoilCond · ASW/ASWmax`.
#[inline(always)]
pub fn soil_conductance<R: Real>(asw: R, asw_max: R) -> R {
    R::cst(MAX_SOIL_COND) * asw / asw_max
}

#[cfg(test)]
mod tests {
    use super::*;

    fn water(asw: f64) -> Water<f64> {
        Water {
            asw,
            conduct_soil: 0.0,
            evapotra_soil: 0.0,
            prcp_runoff: 0.0,
            irrig_supl: 7.0,
            evapo_transp: 0.0,
            f_transp_scale: 0.0,
            water_runoff_polled: 0.0,
        }
    }

    #[test]
    fn bucket_drains_above_max_and_keeps_mass() {
        let mut w = water(90.0);
        bucket(&mut w, 50.0, 20.0, 5.0, 0.0, 100.0);
        assert_eq!(w.evapo_transp, 25.0);
        assert_eq!(w.prcp_runoff, 15.0);
        assert_eq!(w.asw, 100.0);
        assert_eq!(w.f_transp_scale, 1.0);
        assert_eq!(w.irrig_supl, 7.0); // stale, as in r3PG
                                       // in = out + storage change
        assert_eq!(90.0 + 50.0, w.asw + w.evapo_transp + w.prcp_runoff);
    }

    #[test]
    fn bucket_limits_et_and_refills_to_min() {
        let mut w = water(10.0);
        bucket(&mut w, 5.0, 30.0, 0.0, 2.0, 100.0);
        assert_eq!(w.evapo_transp, 15.0);
        assert_eq!(w.f_transp_scale, 0.5);
        assert_eq!(w.asw, 2.0);
        assert_eq!(w.irrig_supl, 2.0);
    }

    #[test]
    fn interception_constant_fraction_when_laimax_is_zero() {
        let mut sp = vec![Cohort::<f64>::zero(); 2];
        let p = Parameters::defaults();
        let pars = [&p, &p];
        let total = interception(&mut sp, &pars, 100.0, 0.0, &[0.0, 0.0], Corrections::NONE);
        assert_eq!(total, 30.0); // two species, 0.15 each: r3PG's double counting
                                 // D3: weighted by the LAI shares, the stand intercepts MaxIntcptn, a leafless one nothing
        let total = interception(&mut sp, &pars, 100.0, 4.0, &[0.25, 0.75], Corrections::D3);
        assert!((total - 15.0).abs() < 1e-12, "{total}");
        assert_eq!(interception(&mut sp, &pars, 100.0, 0.0, &[0.0, 0.0], Corrections::D3), 0.0);
    }
}
