//! Opt-in corrections of r3PG 0.1.7's behaviours that look wrong (`docs/r3pg-differences.md`,
//! D1..D16). The default ([`Corrections::NONE`]) is r3PG bit for bit; each correction replaces
//! one behaviour by the form the 3-PG papers or physics give, named after its entry.
//!
//! A correction is a per-run flag, the same for every lane of a batch, so the model tests it
//! with an ordinary `if`.

use std::fmt;
use std::str::FromStr;

/// A set of corrections (a bit set over D1..D16).
///
/// ```
/// use threepg_core::Corrections;
/// let c: Corrections = "D1,d7".parse().unwrap();
/// assert!(c.has(Corrections::D7) && !c.has(Corrections::D4));
/// assert_eq!(c.to_string(), "D1,D7");
/// assert_eq!("all".parse::<Corrections>().unwrap(), Corrections::ALL);
/// assert!("D5".parse::<Corrections>().is_err()); // no correction: see `Corrections::WITHOUT`
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub struct Corrections(u32);

impl Corrections {
    /// No correction: r3PG 0.1.7 bit for bit.
    pub const NONE: Corrections = Corrections(0);
    /// D1: every species' 3-PGpjs light reads the current month's radiation and day count.
    pub const D1: Corrections = Corrections(1 << 1);
    /// D3: interception with LAImaxIntcptn ≤ 0 is MaxIntcptn weighted by the LAI share.
    pub const D3: Corrections = Corrections(1 << 3);
    /// D4: a cohort without trees neither grows nor dies (no 0/0).
    pub const D4: Corrections = Corrections(1 << 4);
    /// D7: the frost modifier is floored at 0.
    pub const D7: Corrections = Corrections(1 << 7);
    /// D8: the volume after the month's mortality, its signed change, the extracted volume.
    pub const D8: Corrections = Corrections(1 << 8);
    /// D10: relative height 1 where the mean height is 0 (not 0/0).
    pub const D10: Corrections = Corrections(1 << 10);
    /// D11: the month before January is December (12), not "month 0".
    pub const D11: Corrections = Corrections(1 << 11);
    /// D12: the noon solar zenith angle |φ − δ|.
    pub const D12: Corrections = Corrections(1 << 12);
    /// D13: exact π, ln 2 and e, and Γ to double precision.
    pub const D13: Corrections = Corrections(1 << 13);
    /// D15: every due thinning event of a month is applied in that month; the foliage debt is
    /// thinned in leafy months too.
    pub const D15: Corrections = Corrections(1 << 15);
    /// D16: a new cohort enters at the end of its planting month with its tabled stocks (no
    /// litterfall, root turnover nor mortality that month, nothing of the months before).
    pub const D16: Corrections = Corrections(1 << 16);
    /// Every correction there is.
    pub const ALL: Corrections = Corrections(
        Self::D1.0
            | Self::D3.0
            | Self::D4.0
            | Self::D7.0
            | Self::D8.0
            | Self::D10.0
            | Self::D11.0
            | Self::D12.0
            | Self::D13.0
            | Self::D15.0
            | Self::D16.0,
    );
    /// The behaviours without a correction, with the reason (entry number, why not).
    pub const WITHOUT: [(u32, &'static str); 5] = [
        (2, "the soil's net radiation has no published per-species form"),
        (5, "the default already is every later call; RunOptions::first_call gives the first"),
        (6, "the Weibull outputs are undefined without the bias correction; NaN says so"),
        (9, "switch values, within 1e-3 of the switched-off modifier; no other form is published"),
        (14, "the location fallback is an ad hoc rule with no published form"),
    ];

    /// Whether every correction of `other` is in `self`.
    #[inline(always)]
    pub fn has(self, other: Corrections) -> bool {
        self.0 & other.0 == other.0
    }

    /// Whether there is no correction (r3PG's behaviour).
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The corrections of both sets.
    pub fn union(self, other: Corrections) -> Corrections {
        Corrections(self.0 | other.0)
    }

    /// The entry numbers (1..16) in the set, ascending.
    pub fn numbers(self) -> impl Iterator<Item = u32> {
        (1..=16).filter(move |n| self.0 & (1 << n) != 0)
    }

    /// The single correction of entry `n` (`D{n}`), if it has one.
    pub fn of(n: u32) -> Option<Corrections> {
        (1..=16).contains(&n).then(|| Corrections(1 << n)).filter(|c| Self::ALL.has(*c))
    }

    /// The note a run with corrections shows (the command line on stderr, R as a message), or
    /// `None` for r3PG's behaviour.
    pub fn notice(self) -> Option<String> {
        (!self.is_empty()).then(|| {
            format!(
                "corrections of r3PG's behaviours on: {self} (docs/r3pg-differences.md); the results are not r3PG 0.1.7's"
            )
        })
    }

    /// Names of every correction, for messages: `D1, D3, …`.
    pub fn names() -> String {
        Self::ALL.numbers().map(|n| format!("D{n}")).collect::<Vec<_>>().join(", ")
    }
}

impl fmt::Display for Corrections {
    /// `none`, or the names comma-separated (`D1,D7`), as [`FromStr`] reads them.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_empty() {
            return f.write_str("none");
        }
        let names: Vec<String> = self.numbers().map(|n| format!("D{n}")).collect();
        f.write_str(&names.join(","))
    }
}

impl FromStr for Corrections {
    type Err = String;

    /// Comma-separated names `D1`..`D16` (any case, spaces allowed), `all`, or `none`.
    fn from_str(text: &str) -> Result<Self, String> {
        let mut set = Corrections::NONE;
        for name in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            if name.eq_ignore_ascii_case("all") {
                set = set.union(Corrections::ALL);
                continue;
            }
            if name.eq_ignore_ascii_case("none") {
                continue;
            }
            let number = name.strip_prefix(['D', 'd']).and_then(|n| n.parse::<u32>().ok());
            if let Some((n, why)) = number.and_then(|n| Self::WITHOUT.iter().find(|w| w.0 == n)) {
                return Err(format!("D{n} has no correction ({why}); corrections are all, none, {}", Self::names()));
            }
            let one = number
                .and_then(Corrections::of)
                .ok_or_else(|| format!("`{name}` is not a correction; corrections are all, none, {}", Self::names()))?;
            set = set.union(one);
        }
        Ok(set)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_and_display_round_trip() {
        let c: Corrections = " d16 , D1,D4".parse().unwrap();
        assert_eq!(c, Corrections::D1.union(Corrections::D4).union(Corrections::D16));
        assert_eq!(c.to_string(), "D1,D4,D16");
        assert_eq!(Corrections::ALL.to_string().parse::<Corrections>(), Ok(Corrections::ALL));
        assert_eq!(Corrections::ALL.numbers().count(), 11);
        assert_eq!("none".parse::<Corrections>(), Ok(Corrections::NONE));
        assert_eq!(Corrections::NONE.to_string(), "none");
        assert_eq!("".parse::<Corrections>(), Ok(Corrections::NONE));
    }

    #[test]
    fn unknown_names_and_entries_without_correction_are_errors() {
        let e = "D1,D99".parse::<Corrections>().unwrap_err();
        assert!(e.contains("`D99`") && e.contains("D1, D3, D4"), "{e}");
        let e = "D14".parse::<Corrections>().unwrap_err();
        assert!(e.starts_with("D14 has no correction"), "{e}");
        assert!("X1".parse::<Corrections>().is_err());
        // every entry has a correction or a reason, never both
        for n in 1..=16 {
            assert_ne!(Corrections::of(n).is_some(), Corrections::WITHOUT.iter().any(|w| w.0 == n), "D{n}");
        }
    }
}
