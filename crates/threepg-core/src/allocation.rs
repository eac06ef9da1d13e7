//! Biomass partitioning, litterfall, root turnover and the deciduous foliage debt
//! (Landsberg & Waring 1997; Sands & Landsberg 2002; r3PG's deciduous extension).

use crate::catalogue::Parameters;
use crate::real::Real;
use crate::state::Cohort;

/// NPP partitioning fractions (root, stem, foliage) of a cohort:
/// `ηR = pRx pRn / (pRn + (pRx − pRn) f_phys m)` with `m = m0 + (1 − m0) FR`,
/// `ηS = (1 − ηR)/(1 + pFS)`, `ηF = 1 − ηR − ηS`.
#[inline(always)]
pub fn partitioning<R: Real>(p: &Parameters<R>, fertility: R, f_phys: R, pfs: R) -> (R, R, R) {
    let one = R::cst(1.0);
    let m = p.m0 + (one - p.m0) * fertility;
    let root = p.pRx * p.pRn / (p.pRn + (p.pRx - p.pRn) * f_phys * m);
    let stem = (one - root) / (one + pfs);
    (root, stem, one - root - stem)
}

/// One month of growth and turnover of a cohort.
///
/// Dormant months: no growth and no root turnover; the foliage moved into the debt is the
/// litterfall of the first dormant month. Leafy months: foliage is restored from the debt
/// when it is 0, NPP first repays the debt, the rest is partitioned; litterfall `gammaF · WF`
/// and root turnover `gammaR · WR` are removed. `npp` is the water-scaled NPP (t DM/ha).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn grow<R: Real>(
    s: &mut Cohort<R>,
    p: &Parameters<R>,
    npp: R,
    gamma_f: R,
    dormant: R::Mask,
    first_dormant: R::Mask,
) {
    let zero = R::cst(0.0);
    // leafy branch
    let wf = s.biom_foliage.set_where(s.biom_foliage.eq(zero), s.biom_foliage_debt);
    let enough = npp.ge(s.biom_foliage_debt);
    let npp_left = R::select(enough, npp - s.biom_foliage_debt, zero);
    let debt = R::select(enough, zero, s.biom_foliage_debt - npp);
    let loss_f = gamma_f * wf;
    let loss_r = p.gammaR * s.biom_root;
    let incr_f = npp_left * s.npp_fract_foliage;
    let incr_r = npp_left * s.npp_fract_root;
    let incr_s = npp_left * s.npp_fract_stem;

    s.biom_loss_foliage = R::select(dormant, R::select(first_dormant, s.biom_foliage_debt, zero), loss_f);
    s.biom_loss_root = R::select(dormant, zero, loss_r);
    s.biom_incr_foliage = R::select(dormant, zero, incr_f);
    s.biom_incr_root = R::select(dormant, zero, incr_r);
    s.biom_incr_stem = R::select(dormant, zero, incr_s);
    s.biom_foliage = R::select(dormant, s.biom_foliage, wf + incr_f - loss_f);
    s.biom_root = R::select(dormant, s.biom_root, s.biom_root + incr_r - loss_r);
    s.biom_stem = R::select(dormant, s.biom_stem, s.biom_stem + incr_s);
    s.biom_foliage_debt = R::select(dormant, s.biom_foliage_debt, debt);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fractions_sum_to_one() {
        let p = Parameters::defaults();
        let (r, s, f) = partitioning(&p, 0.5, 0.6, 0.8);
        assert!((r + s + f - 1.0).abs() < 1e-15);
        assert!(r > p.pRn && r < p.pRx);
    }

    #[test]
    fn leafy_month_repays_debt_first() {
        let p = Parameters::defaults();
        let mut s = Cohort::<f64>::zero();
        s.biom_foliage_debt = 2.0;
        s.biom_root = 10.0;
        s.biom_stem = 50.0;
        s.npp_fract_foliage = 0.5;
        s.npp_fract_root = 0.3;
        s.npp_fract_stem = 0.2;
        grow(&mut s, &p, 3.0, 0.01, false, false);
        assert_eq!(s.biom_foliage_debt, 0.0);
        assert_eq!(s.biom_incr_stem, 0.2); // (3 − 2) · 0.2
                                           // foliage restored from the debt, then grown and shed
        assert!((s.biom_foliage - (2.0 + 0.5 - 0.02)).abs() < 1e-15);
        assert!((s.biom_root - (10.0 + 0.3 - 0.15)).abs() < 1e-15);
    }

    #[test]
    fn dormant_month_keeps_stocks() {
        let p = Parameters::defaults();
        let mut s = Cohort::<f64>::zero();
        s.biom_foliage_debt = 2.0;
        s.biom_root = 10.0;
        grow(&mut s, &p, 3.0, 0.01, true, true);
        assert_eq!(s.biom_loss_foliage, 2.0);
        assert_eq!(s.biom_root, 10.0);
        assert_eq!(s.biom_foliage_debt, 2.0);
    }
}
