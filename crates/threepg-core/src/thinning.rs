//! Management thinning: at the first month in which the cohort's age reaches the next event's
//! age, trees are removed down to the event's stem number, taking stem, root and foliage mass
//! in the event's ratios to the mean tree (r3PG's thinning table).

use crate::corrections::Corrections;
use crate::inputs::Thinning;
use crate::real::{Mask, Real};
use crate::state::Cohort;

/// The event with index `idx` (a number, so that lanes may be at different events; the first
/// event where `idx` is past the end), or `None` when there are no events.
#[inline(always)]
fn event_at<R: Real>(events: &[Thinning<R>], idx: R) -> Option<Thinning<R>> {
    let first = events.first()?;
    // every lane at the same event (runs that share a schedule): no selects
    let k = idx.first();
    if idx.identical(R::cst(k)) {
        return Some(*events.get(k as usize).unwrap_or(first));
    }
    let mut e = *first;
    for (k, ev) in events.iter().enumerate().skip(1) {
        let here = idx.eq(R::cst(k as f64));
        e = ev.zip_with(&e, |a, b| R::select(here, *a, *b));
    }
    Some(e)
}

/// Applies the due thinning event of one cohort, if any. Returns the lanes where trees were
/// removed (which triggers the size correction). At most one event is consumed per month,
/// whether or not the cohort had more trees than the target. In a dormant month the foliage
/// debt takes the foliage ratio instead of the (zero) foliage.
///
/// With [`Corrections::D15`] every event due at `age` is applied this month, in the order of
/// the table (r3PG applies one a month, so events due together or already past come late),
/// and the foliage debt is thinned with the foliage ratio in every month: the trees removed
/// take the foliage they would regrow.
#[inline(always)]
pub fn apply<R: Real>(
    s: &mut Cohort<R>,
    events: &[Thinning<R>],
    age: f64,
    dormant: R::Mask,
    corrections: Corrections,
) -> R::Mask {
    let all_due = corrections.has(Corrections::D15);
    let rounds = if all_due { events.len() } else { 1 };
    let mut cut = R::Mask::splat(false);
    for _ in 0..rounds {
        let Some((due, cut_now)) = apply_one(s, events, age, dormant, all_due) else { break };
        cut = cut | cut_now;
        if !due.any() {
            break;
        }
    }
    cut
}

/// The next event of one cohort where it is due: returns the lanes where it was due and those
/// where trees were removed, `None` without events. `debt_always`: thin the foliage debt in
/// leafy months too.
#[inline(always)]
fn apply_one<R: Real>(
    s: &mut Cohort<R>,
    events: &[Thinning<R>],
    age: f64,
    dormant: R::Mask,
    debt_always: bool,
) -> Option<(R::Mask, R::Mask)> {
    let c = R::cst;
    let zero = c(0.0);
    let ev = event_at(events, s.thin_next)?;
    let due = s.thin_next.lt(c(events.len() as f64)) & c(age).ge(ev.age);
    if !due.any() {
        return Some((due, due));
    }
    let cut = due & s.stems_n.gt(ev.stems_n);
    let f = (s.stems_n - ev.stems_n) / s.stems_n;
    let one = c(1.0);
    let stems = s.stems_n * (one - f);
    let whole = (f * ev.stem).gt(one) | (f * ev.root).gt(one) | (f * ev.foliage).gt(one);
    let foliage_factor = one - f * ev.foliage;
    let keep = |x: R, factor: R| R::select(whole, zero, x * factor);
    let debt = if debt_always {
        keep(s.biom_foliage_debt, foliage_factor)
    } else {
        R::select(dormant, keep(s.biom_foliage_debt, foliage_factor), s.biom_foliage_debt)
    };
    let foliage = R::select(dormant, s.biom_foliage, keep(s.biom_foliage, foliage_factor));
    let root = keep(s.biom_root, one - f * ev.root);
    let stem = keep(s.biom_stem, one - f * ev.stem);
    s.stems_n = R::select(cut, R::select(whole, zero, stems), s.stems_n);
    s.biom_foliage_debt = R::select(cut, debt, s.biom_foliage_debt);
    s.biom_foliage = R::select(cut, foliage, s.biom_foliage);
    s.biom_root = R::select(cut, root, s.biom_root);
    s.biom_stem = R::select(cut, stem, s.biom_stem);
    s.thin_next = R::select(due, s.thin_next + one, s.thin_next);
    Some((due, cut))
}

#[cfg(test)]
mod tests {
    use super::*;

    const NONE: Corrections = Corrections::NONE;

    fn ev(age: f64, n: f64, ratio: f64) -> Thinning<f64> {
        Thinning { age, stems_n: n, stem: ratio, root: ratio, foliage: ratio }
    }

    #[test]
    fn thins_to_target_once_per_month() {
        let mut s = Cohort::<f64>::zero();
        s.stems_n = 1000.0;
        s.biom_stem = 100.0;
        s.biom_root = 20.0;
        s.biom_foliage = 5.0;
        let events = [ev(10.0, 600.0, 1.0), ev(10.0, 400.0, 1.0)];
        let start = s;
        assert!(!apply(&mut s, &events, 9.5, false, NONE));
        assert!(apply(&mut s, &events, 10.0, false, NONE));
        assert_eq!(s.stems_n, 600.0);
        assert!((s.biom_stem - 60.0).abs() < 1e-12);
        assert_eq!(s.thin_next, 1.0);
        // the second event (past due) comes the next month
        assert!(apply(&mut s, &events, 10.1, false, NONE));
        assert!((s.stems_n - 400.0).abs() < 1e-9);
        assert!(!apply(&mut s, &events, 11.0, false, NONE));
        // D15: both in the month they are due
        let mut s = start;
        assert!(!apply(&mut s, &events, 9.5, false, Corrections::D15));
        assert!(apply(&mut s, &events, 10.0, false, Corrections::D15));
        assert!((s.stems_n - 400.0).abs() < 1e-9);
        assert!((s.biom_stem - 40.0).abs() < 1e-12);
        assert_eq!(s.thin_next, 2.0);
        assert!(!apply(&mut s, &events, 10.1, false, Corrections::D15));
    }

    #[test]
    fn d15_thins_the_foliage_debt_in_leafy_months() {
        let mut s = Cohort::<f64>::zero();
        s.stems_n = 1000.0;
        s.biom_foliage = 5.0;
        s.biom_foliage_debt = 2.0;
        let mut r3pg = s;
        assert!(apply(&mut r3pg, &[ev(1.0, 500.0, 1.0)], 1.0, false, NONE));
        assert_eq!((r3pg.biom_foliage, r3pg.biom_foliage_debt), (2.5, 2.0));
        assert!(apply(&mut s, &[ev(1.0, 500.0, 1.0)], 1.0, false, Corrections::D15));
        assert_eq!((s.biom_foliage, s.biom_foliage_debt), (2.5, 1.0));
    }

    #[test]
    fn event_is_consumed_without_trees_to_remove() {
        let mut s = Cohort::<f64>::zero();
        s.stems_n = 300.0;
        assert!(!apply(&mut s, &[ev(1.0, 500.0, 1.0)], 2.0, false, NONE));
        assert_eq!((s.stems_n, s.thin_next), (300.0, 1.0));
    }

    #[test]
    fn thinning_from_above_can_remove_the_cohort() {
        let mut s = Cohort::<f64>::zero();
        s.stems_n = 1000.0;
        s.biom_stem = 100.0;
        assert!(apply(&mut s, &[ev(1.0, 400.0, 2.0)], 2.0, false, NONE));
        assert_eq!((s.stems_n, s.biom_stem), (0.0, 0.0));
    }
}
