//! The draws of a sampler: chains of points in the model's (natural) coordinates, with the log
//! density of each draw and the sampler's per-draw statistics (acceptance, divergences, step
//! size, ...), laid out as ArviZ's `posterior` and `sample_stats` groups (dims `chain`, `draw`).

use crate::CalibrationError;
use std::fmt::Write as _;

/// One chain: `values[d * dim + q]` is quantity `q` at draw `d`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Chain {
    /// The draws, draw-major (`dim` values per draw), in natural coordinates.
    pub values: Vec<f64>,
    /// The log posterior density of each draw (ArviZ's `lp`), on the sampler's coordinates.
    pub log_density: Vec<f64>,
    /// Named per-draw statistics (ArviZ's `sample_stats`: `acceptance_rate`, `diverging`,
    /// `step_size`, `tree_depth`, `n_steps`, ...), each with one value per draw.
    pub stats: Vec<(String, Vec<f64>)>,
}

impl Chain {
    /// The number of draws, given the number of quantities.
    pub fn len(&self, dim: usize) -> usize {
        self.values.len().checked_div(dim).unwrap_or(0)
    }

    /// The statistic named `name`, if the sampler records it.
    pub fn stat(&self, name: &str) -> Option<&[f64]> {
        self.stats.iter().find(|(n, _)| n == name).map(|(_, v)| v.as_slice())
    }
}

/// The chains of one sampler run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Draws {
    /// The quantities, in the order of each draw's values.
    pub names: Vec<String>,
    /// The chains (all of the same length).
    pub chains: Vec<Chain>,
}

impl Draws {
    /// The number of quantities.
    pub fn dim(&self) -> usize {
        self.names.len()
    }

    /// The number of draws per chain (the shortest chain's).
    pub fn draws(&self) -> usize {
        self.chains.iter().map(|c| c.len(self.dim())).min().unwrap_or(0)
    }

    /// Quantity `q` as one vector of draws per chain (what the diagnostics take).
    pub fn quantity(&self, q: usize) -> Vec<Vec<f64>> {
        let (dim, n) = (self.dim(), self.draws());
        self.chains.iter().map(|c| (0..n).map(|d| c.values[d * dim + q]).collect()).collect()
    }

    /// Every draw of every chain, chain after chain (e.g. for posterior predictions).
    pub fn points(&self) -> Vec<Vec<f64>> {
        let (dim, n) = (self.dim(), self.draws());
        self.chains.iter().flat_map(|c| (0..n).map(move |d| c.values[d * dim..(d + 1) * dim].to_vec())).collect()
    }

    /// The draws as a long CSV table: `chain,draw,<names...>,lp,<stats...>`, one row per draw.
    pub fn to_csv(&self) -> String {
        let (dim, n) = (self.dim(), self.draws());
        let stat_names: Vec<&str> =
            self.chains.first().map(|c| c.stats.iter().map(|(s, _)| s.as_str()).collect()).unwrap_or_default();
        let mut out = String::from("chain,draw");
        for name in self.names.iter().map(String::as_str).chain(["lp"]).chain(stat_names.iter().copied()) {
            out.push(',');
            out.push_str(name);
        }
        out.push('\n');
        for (c, chain) in self.chains.iter().enumerate() {
            for d in 0..n {
                let _ = write!(out, "{c},{d}");
                for v in &chain.values[d * dim..(d + 1) * dim] {
                    let _ = write!(out, ",{v:?}");
                }
                let _ = write!(out, ",{:?}", chain.log_density.get(d).copied().unwrap_or(f64::NAN));
                for name in &stat_names {
                    let v = chain.stat(name).and_then(|s| s.get(d)).copied().unwrap_or(f64::NAN);
                    let _ = write!(out, ",{v:?}");
                }
                out.push('\n');
            }
        }
        out
    }
}

impl Draws {
    /// Reads draws written by [`Draws::to_csv`] (`file` names the table in errors): the columns
    /// between `draw` and `lp` are the quantities, those after `lp` the statistics; the rows of
    /// each chain in order.
    pub fn from_csv(text: &str, file: &str) -> Result<Draws, CalibrationError> {
        let bad = |row: usize, what: String| CalibrationError::Draws(format!("{file}, row {row}: {what}"));
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap_or("").split(',').map(str::trim).collect();
        let lp = header.iter().position(|h| *h == "lp");
        let Some(lp) = lp.filter(|&lp| header.len() > 2 && header[0] == "chain" && header[1] == "draw" && lp > 2)
        else {
            return Err(bad(1, "the header is not `chain,draw,<quantities...>,lp[,<statistics...>]`".into()));
        };
        let names: Vec<String> = header[2..lp].iter().map(|s| s.to_string()).collect();
        let stat_names: Vec<String> = header[lp + 1..].iter().map(|s| s.to_string()).collect();
        let mut draws = Draws { names, chains: Vec::new() };
        for (i, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
            let row = i + 2;
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if fields.len() != header.len() {
                return Err(bad(row, format!("{} fields, the header has {}", fields.len(), header.len())));
            }
            let number = |k: usize| {
                fields[k]
                    .parse::<f64>()
                    .map_err(|_| bad(row, format!("column \"{}\": `{}` is not a number", header[k], fields[k])))
            };
            let chain: usize = fields[0]
                .parse()
                .map_err(|_| bad(row, format!("column \"chain\": `{}` is not a chain number", fields[0])))?;
            if chain > draws.chains.len() {
                return Err(bad(
                    row,
                    format!("column \"chain\": chain {chain} comes before chain {}", draws.chains.len()),
                ));
            }
            if chain == draws.chains.len() {
                draws.chains.push(Chain {
                    stats: stat_names.iter().map(|n| (n.clone(), Vec::new())).collect(),
                    ..Chain::default()
                });
            }
            let c = &mut draws.chains[chain];
            for k in 2..lp {
                c.values.push(number(k)?);
            }
            c.log_density.push(number(lp)?);
            for (j, k) in (lp + 1..header.len()).enumerate() {
                c.stats[j].1.push(number(k)?);
            }
        }
        if draws.chains.is_empty() {
            return Err(bad(2, "no draws".into()));
        }
        let dim = draws.dim();
        let first = draws.chains[0].len(dim);
        if let Some((c, chain)) = draws.chains.iter().enumerate().find(|(_, c)| c.len(dim) != first) {
            return Err(CalibrationError::Draws(format!(
                "{file}: chain {c} has {} draws and chain 0 has {first}: every chain needs the same number of draws",
                chain.len(dim)
            )));
        }
        Ok(draws)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_csv_table_of_draws_reads_back_and_chains_of_unequal_length_are_an_error() {
        let text = "chain,draw,alphaCx,lp,diverging\n0,0,0.05,-1,0\n0,1,0.06,-2,1\n1,0,0.07,-3,0\n1,1,0.08,-4,0\n";
        let d = Draws::from_csv(text, "d.csv").unwrap();
        assert_eq!((d.chains.len(), d.draws(), d.dim()), (2, 2, 1));
        assert_eq!(d.points(), vec![vec![0.05], vec![0.06], vec![0.07], vec![0.08]]);
        assert_eq!(d.chains[0].stat("diverging"), Some(&[0.0, 1.0][..]));
        assert_eq!(Draws::from_csv(&d.to_csv(), "d.csv").unwrap(), d);
        let ragged = "chain,draw,alphaCx,lp\n0,0,0.05,-1\n0,1,0.06,-2\n1,0,0.07,-3\n";
        let e = Draws::from_csv(ragged, "d.csv").unwrap_err().to_string();
        assert!(e.contains("d.csv: chain 1 has 1 draws and chain 0 has 2"), "{e}");
    }
}
