//! Which outputs to keep: variables and groups by r3PG name, and which months.

use threepg_core::catalogue::GROUPS;
use threepg_core::{Inputs, Var, YearMonth};

/// The time axis to keep.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Months {
    /// Every month.
    All,
    /// The first month and then every twelfth (the same calendar month each year).
    Yearly,
    /// Only these calendar months (1..=12).
    Calendar(Vec<u32>),
}

/// Variables and months chosen by the user.
#[derive(Debug, Clone)]
pub struct Selection {
    pub variables: Vec<Var>,
    pub months: Months,
}

impl Selection {
    /// Parses `--variables`, `--groups`, `--every` and `--months`. Both lists empty: all 106
    /// variables.
    pub fn parse(
        variables: Option<&str>,
        groups: Option<&str>,
        every: Option<&str>,
        months: Option<&str>,
    ) -> Result<Self, String> {
        for (option, text) in [("--variables", variables), ("--groups", groups)] {
            if text.is_some_and(|t| list(Some(t)).next().is_none()) {
                return Err(format!(
                    "{option} is empty: name at least one (or leave the option out for all variables)"
                ));
            }
        }
        let mut vars = Vec::new();
        for name in list(groups) {
            if !GROUPS.contains(&name) {
                return Err(format!("--groups: unknown group `{name}`; the groups are {}", GROUPS.join(", ")));
            }
            vars.extend(Var::ALL.iter().filter(|v| v.info().group == name));
        }
        for name in list(variables) {
            let v = Var::from_name(name).ok_or_else(|| {
                let close: Vec<&str> = Var::ALL
                    .iter()
                    .map(|v| v.name())
                    .filter(|n| {
                        n.to_lowercase().contains(&name.to_lowercase())
                            || name.to_lowercase().contains(&n.to_lowercase())
                    })
                    .collect();
                let hint =
                    if close.is_empty() { String::new() } else { format!(" (did you mean {}?)", close.join(", ")) };
                format!("--variables: unknown variable `{name}`{hint}; `threepg variables` lists them")
            })?;
            vars.push(v);
        }
        if vars.is_empty() {
            vars = Var::ALL.to_vec();
        }
        // the order the user gave (groups in catalogue order), each variable once
        let mut seen = std::collections::HashSet::new();
        vars.retain(|v| seen.insert(*v));
        let months = match (every, months) {
            (Some(_), Some(_)) => return Err("--every and --months cannot be combined".into()),
            (Some("month"), None) | (None, None) => Months::All,
            (Some("year"), None) => Months::Yearly,
            (Some(e), None) => return Err(format!("--every {e}: allowed values are month and year")),
            (None, Some(m)) => {
                let mut ms = Vec::new();
                for x in list(Some(m)) {
                    match x.parse::<u32>() {
                        Ok(v @ 1..=12) => ms.push(v),
                        _ => return Err(format!("--months: `{x}` is not a calendar month 1..12")),
                    }
                }
                Months::Calendar(ms)
            }
        };
        Ok(Selection { variables: vars, months })
    }

    /// Whether output row `index` (0 = initial state), dated `date`, is kept.
    pub fn keeps_month(&self, index: usize, date: YearMonth) -> bool {
        match &self.months {
            Months::All => true,
            Months::Yearly => index.is_multiple_of(12),
            Months::Calendar(ms) => ms.contains(&date.month),
        }
    }
}

/// The output row (0 = initial state) of `last`, `first` or a simulated month `YYYY-MM`.
pub fn output_row(text: &str, inputs: &Inputs<f64>) -> Result<usize, String> {
    inputs.output_row(text)
}

fn list(s: Option<&str>) -> impl Iterator<Item = &str> {
    s.unwrap_or("").split(',').map(str::trim).filter(|x| !x.is_empty())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_and_variables_combine() {
        let s = Selection::parse(Some("dbh,biom_stem,asw"), Some("water_use"), None, None).unwrap();
        assert!(s.variables.contains(&Var::asw) && s.variables.contains(&Var::dbh));
        assert_eq!(s.variables.len(), 13 + 2);
        let s = Selection::parse(Some("lai,dbh,lai"), None, None, None).unwrap();
        assert_eq!(s.variables, vec![Var::lai, Var::dbh]);
        let e = Selection::parse(Some("biomstem"), None, None, None).unwrap_err();
        assert!(e.contains("unknown variable `biomstem`"), "{e}");
        assert!(Selection::parse(None, Some("stocks"), Some("year"), None)
            .unwrap()
            .keeps_month(12, YearMonth::new(2001, 1)));
        assert!(Selection::parse(None, None, None, Some("13")).is_err());
        let ex = threepg_core::example::inputs();
        assert_eq!(output_row("last", &ex), Ok(ex.n_months() - 1));
        assert_eq!(output_row("2001-03", &ex), Ok(14));
        assert!(output_row("2001-13", &ex).is_err());
        assert!(output_row("1999-12", &ex).unwrap_err().contains("not a simulated month"));
    }
}
