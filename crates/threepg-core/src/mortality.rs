//! Tree mortality: density-independent (stress) mortality with the age curve gammaN, and
//! density-dependent self-thinning by the −3/2 power rule (Sands & Landsberg 2002).

use crate::catalogue::Parameters;
use crate::corrections::Corrections;
use crate::real::{Mask, Real};
use crate::state::Cohort;

/// The stems and stocks that mortality changes.
#[derive(Clone, Copy)]
struct Stocks<R> {
    stems_n: R,
    foliage: R,
    root: R,
    stem: R,
}

impl<R: Real> Stocks<R> {
    #[inline(always)]
    fn of(s: &Cohort<R>) -> Self {
        Stocks { stems_n: s.stems_n, foliage: s.biom_foliage, root: s.biom_root, stem: s.biom_stem }
    }

    /// The stocks after `dead` trees (trees/ha) die, each taking the fractions mF, mR, mS of
    /// the mean tree's foliage, root and stem mass.
    #[inline(always)]
    fn without(self, p: &Parameters<R>, dead: R) -> Self {
        Stocks {
            foliage: self.foliage - p.mF * dead * (self.foliage / self.stems_n),
            root: self.root - p.mR * dead * (self.root / self.stems_n),
            stem: self.stem - p.mS * dead * (self.stem / self.stems_n),
            stems_n: self.stems_n - dead,
        }
    }

    /// Writes these stocks into `s` where `m`.
    #[inline(always)]
    fn store(self, s: &mut Cohort<R>, m: R::Mask) {
        s.stems_n = R::select(m, self.stems_n, s.stems_n);
        s.biom_foliage = R::select(m, self.foliage, s.biom_foliage);
        s.biom_root = R::select(m, self.root, s.biom_root);
        s.biom_stem = R::select(m, self.stem, s.biom_stem);
    }
}

/// Where a cohort neither grows nor dies this month (the `dormant` mask that growth,
/// stress mortality and self-thinning take): in r3PG its leafless season (`dormant`).
///
/// r3PG lets a cohort without trees (not planted yet, or removed) grow and die: its loss per
/// tree is 0/0 = NaN, and so are its partitioning fractions at negative ages (the age
/// modifier), and the NaN reaches every species through ΣLAI (D4). With
/// [`Corrections::D4`] a cohort without trees rests (no trees, no growth nor mortality: the
/// mean tree's loss `m · W / N` of Sands & Landsberg 2002 exists only where N > 0).
///
/// r3PG sets a new cohort's stocks at the start of the month in which its age (at the end of
/// the month) is 0, then takes litterfall, root turnover and mortality from them without
/// giving it light (D16). With [`Corrections::D16`] it rests in that month: it enters at age
/// 0, at the end of the month, with its tabled stocks and trees.
#[inline(always)]
pub fn resting<R: Real>(s: &Cohort<R>, dormant: R::Mask, age: f64, corrections: Corrections) -> R::Mask {
    if corrections.has(Corrections::D16) && age == 0.0 {
        return R::Mask::splat(true);
    }
    if corrections.has(Corrections::D4) {
        dormant | s.stems_n.eq(R::cst(0.0))
    } else {
        dormant
    }
}

/// Stress mortality of a cohort in a leafy month with gammaN > 0 (%/year):
/// `min(gammaN · N / 12 / 100, N)` trees die. Returns the lanes where trees were removed.
/// In dormant months (see [`resting`]) the output is 0; otherwise r3PG keeps the last value.
#[inline(always)]
pub fn stress<R: Real>(s: &mut Cohort<R>, p: &Parameters<R>, gamma_n: R, dormant: R::Mask) -> R::Mask {
    let zero = R::cst(0.0);
    let active = !dormant & gamma_n.gt(zero);
    if active.any() {
        let dead = (gamma_n * s.stems_n / R::cst(12.0) / R::cst(100.0)).min(s.stems_n);
        Stocks::of(s).without(p, dead).store(s, active);
        s.mort_stress = R::select(active, dead, s.mort_stress);
    }
    s.mort_stress = s.mort_stress.set_where(dormant, zero);
    active
}

/// Self-thinning of the cohorts: where the mean stem mass exceeds the self-thinning limit
/// `wSx1000 (1000/N')^thinPower` (N' = stems as if the species filled the stand by its basal
/// area share `bap`), trees die until the limit holds again ([`self_thinning_mortality`]). A
/// mortality of all trees or more removes the cohort. Returns the lanes where trees died.
#[inline(always)]
pub fn self_thinning<R: Real>(s: &mut Cohort<R>, p: &Parameters<R>, bap: R, dormant: R::Mask) -> R::Mask {
    let zero = R::cst(0.0);
    let n_eq = s.stems_n / bap;
    s.biom_tree_max = p.wSx1000 * (R::cst(1000.0) / n_eq).powf(p.thinPower);
    let active = !dormant & s.biom_tree_max.lt(s.biom_tree);
    if active.any() {
        let dead = self_thinning_mortality(n_eq, s.biom_stem / bap, p.mS, p.wSx1000, p.thinPower) * bap;
        let all = !dead.lt(s.stems_n);
        let survivors = Stocks::of(s).without(p, dead);
        let none = Stocks { stems_n: zero, foliage: zero, root: zero, stem: zero };
        survivors.store(s, active & !all);
        none.store(s, active & all);
        s.mort_thinn = R::select(active, dead, s.mort_thinn);
    }
    s.mort_thinn = s.mort_thinn.set_where(dormant, zero);
    active
}

/// Trees (per ha) that must die so that the remaining stem mass `ws` (t/ha) of `stems_n`
/// trees meets the self-thinning line, by r3PG's Newton iteration on n (thousands of trees):
/// `wSx1000 n^(1−p) − x1 n − (1 − mS) ws = 0` with `x1 = 1000 mS ws / N`, at most 5 steps,
/// stopping when |Δn| ≤ 0.001 or n ≤ 0; each lane stops at its own step.
#[inline(always)]
pub fn self_thinning_mortality<R: Real>(stems_n: R, ws: R, ms: R, wsx1000: R, thin_power: R) -> R {
    let c = R::cst;
    let one = c(1.0);
    let mut n = stems_n / c(1000.0);
    let x1 = c(1000.0) * ms * ws / stems_n;
    let mut running = R::Mask::splat(true);
    for _ in 0..5 {
        running = running & n.gt(c(0.0));
        if !running.any() {
            break;
        }
        let x2 = wsx1000 * n.powf(one - thin_power);
        let f = x2 - x1 * n - (one - ms) * ws;
        let df = (one - thin_power) * x2 / n - x1;
        let dn = -f / df;
        n = R::select(running, n + dn, n);
        running = running & !dn.abs().le(c(0.001));
    }
    stems_n - c(1000.0) * n
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn newton_lands_on_the_self_thinning_line() {
        // 2000 trees with 300 t/ha of stem (150 kg/tree), limit 300 kg/tree at 1000 trees, p = 1.5, mS = 0.2
        let (n0, ws, ms, wsx, pw) = (2000.0_f64, 300.0, 0.2, 300.0, 1.5);
        let dead = self_thinning_mortality(n0, ws, ms, wsx, pw);
        let n = (n0 - dead) / 1000.0;
        let remaining = ws - ms * dead * ws / n0;
        let limit = wsx * n.powf(1.0 - pw); // t/ha at the new density
        assert!(dead > 0.0 && dead < n0);
        assert!((remaining - limit).abs() < 1e-3 * limit, "{remaining} vs {limit}");
    }

    #[test]
    fn stress_mortality_removes_mean_trees() {
        let mut p = Parameters::defaults();
        p.mF = 0.0;
        p.mR = 0.5;
        p.mS = 0.5;
        let mut s = Cohort::<f64>::zero();
        s.stems_n = 1200.0;
        s.biom_stem = 120.0;
        s.biom_root = 24.0;
        s.biom_foliage = 6.0;
        let did = stress(&mut s, &p, 2.0, false);
        assert!(did);
        assert_eq!(s.mort_stress, 2.0); // 2 %/year of 1200 trees in one month
        assert_eq!(s.stems_n, 1198.0);
        assert!((s.biom_stem - (120.0 - 0.5 * 2.0 * 0.1)).abs() < 1e-12);
        assert_eq!(s.biom_foliage, 6.0);
        // dormant: no mortality, output 0
        let did = stress(&mut s, &p, 2.0, true);
        assert!(!did);
        assert_eq!(s.mort_stress, 0.0);
        // a cohort without trees: NaN stocks, or (D4) it rests
        let mut empty = Cohort::<f64>::zero();
        empty.biom_stem = 1.0;
        let rests = resting(&empty, false, 5.0, Corrections::NONE);
        assert!(stress(&mut empty, &p, 2.0, rests));
        assert!(empty.biom_stem.is_nan());
        let empty = Cohort::<f64>::zero();
        assert!(resting(&empty, false, 5.0, Corrections::D4));
        assert!(!resting(&s, false, 5.0, Corrections::D4));
        assert!(resting(&s, false, 0.0, Corrections::D16) && !resting(&s, false, 0.0, Corrections::D4));
    }
}
