//! Carbon isotope discrimination δ13C of new photosynthate and tissue (Wei et al. 2014, Plant
//! Cell Environ. 37:82–100; For. Ecol. Manage. 313:69–82). Diagnostic only: no feedback on
//! growth.

use crate::catalogue::Parameters;
use crate::real::Real;
use crate::state::Cohort;

/// Month-level inputs of the δ13C diagnostics.
pub struct IsotopeClimate<R> {
    /// Days in the month.
    pub days: R,
    /// Mean air temperature (°C).
    pub tmp_ave: R,
    /// Atmospheric CO2 (ppm).
    pub co2: R,
    /// δ13C of atmospheric CO2 (‰).
    pub d13catm: R,
    /// Air pressure, kPa.
    pub air_pressure: R,
}

/// Sets canopy_cover, Gw_mol, Gc_mol (mol m⁻² s⁻¹), InterCi (mol/mol), D13CNewPS and
/// D13CTissue (‰) of a cohort from its GPP and canopy conductance.
#[inline(always)]
pub fn discrimination<R: Real>(s: &mut Cohort<R>, p: &Parameters<R>, cl: &IsotopeClimate<R>) {
    let c = R::cst;
    let zero = c(0.0);
    let gpp_molsec = s.gpp * c(100.0) / (cl.days * c(24.0) * c(3600.0) * p.gDM_mol);
    s.gw_mol = s.conduct_canopy * c(44.6) * (c(273.15) / (c(273.15) + cl.tmp_ave)) * (cl.air_pressure / c(101.3));
    let cover = s.stems_n * (s.crown_width + c(0.25)).sq() / c(10000.0);
    s.canopy_cover = cover.set_where(cover.gt(c(1.0)), c(1.0));
    s.gc_mol = s.gw_mol * p.RGcGw / c(0.0000001).max(s.canopy_cover);
    let ca = cl.co2 * c(0.000001);
    let ci = ca - gpp_molsec / s.gc_mol;
    let new_ps = cl.d13catm - p.aFracDiffu - (p.bFracRubi - p.aFracDiffu) * (ci / ca);
    let closed = s.gc_mol.eq(zero);
    s.inter_ci = ci.set_where(closed, zero);
    s.d13c_new_ps = new_ps.set_where(closed, zero);
    s.d13c_tissue = (new_ps + p.D13CTissueDif).set_where(closed, zero);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_conductance_gives_zeros_and_ci_equals_ca_without_gpp() {
        let p = Parameters::defaults();
        let cl = IsotopeClimate { days: 30.0, tmp_ave: 15.0, co2: 400.0, d13catm: -8.0, air_pressure: 101.3 };
        let mut s = Cohort::<f64>::zero();
        discrimination(&mut s, &p, &cl);
        assert_eq!((s.inter_ci, s.d13c_new_ps, s.d13c_tissue), (0.0, 0.0, 0.0));
        s.conduct_canopy = 0.01;
        s.stems_n = 1000.0;
        s.crown_width = 4.0;
        discrimination(&mut s, &p, &cl);
        assert!((s.inter_ci - 400e-6).abs() < 1e-18);
        // Δ = atm − a − (b − a)·1
        assert!((s.d13c_new_ps - (-8.0 - 27.0)).abs() < 1e-12);
    }
}
