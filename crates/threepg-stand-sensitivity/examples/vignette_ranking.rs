//! The Solling Morris ranking beside the r3PG vignette's stored result: Spearman's rank
//! correlation of `μ*` over the factors that are non-zero in both, and the overlap of the two
//! top-10 lists. Used by docs/sensitivity.md.
//!
//! ```sh
//! cargo run --release -p threepg-stand-sensitivity --example vignette_ranking -- morris.csv ../shared/data/solling/morris_r3pg.csv
//! ```
//! `morris.csv` is `threepg sensitivity morris`'s table (`factor,mu,mu_star,...`), the second
//! file the vignette's `parameter,mu.star,sigma`.

use std::collections::HashMap;

/// `name -> value` of the columns `key` and `value` of a CSV file.
fn column(path: &str, key: &str, value: &str) -> Result<HashMap<String, f64>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let at = |c: &str| header.iter().position(|h| *h == c).ok_or_else(|| format!("{path}: no column {c}"));
    let (k, v) = (at(key)?, at(value)?);
    lines
        .filter(|l| !l.is_empty())
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            let x = cells.get(v).and_then(|s| s.parse().ok()).ok_or_else(|| format!("{path}: bad row `{l}`"))?;
            Ok((cells[k].to_string(), x))
        })
        .collect()
}

/// Ranks (1 = smallest), ties sharing their mean rank.
fn ranks(x: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..x.len()).collect();
    order.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
    let mut r = vec![0.0; x.len()];
    let mut i = 0;
    while i < order.len() {
        let j = (i..order.len()).take_while(|&j| x[order[j]] == x[order[i]]).last().unwrap_or(i);
        for &o in &order[i..=j] {
            r[o] = (i + j) as f64 / 2.0 + 1.0;
        }
        i = j + 1;
    }
    r
}

/// Pearson correlation of the ranks.
fn spearman(a: &[f64], b: &[f64]) -> f64 {
    let (ra, rb) = (ranks(a), ranks(b));
    let n = ra.len() as f64;
    let (ma, mb) = (ra.iter().sum::<f64>() / n, rb.iter().sum::<f64>() / n);
    let cov: f64 = ra.iter().zip(&rb).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let va: f64 = ra.iter().map(|x| (x - ma).powi(2)).sum();
    let vb: f64 = rb.iter().map(|y| (y - mb).powi(2)).sum();
    cov / (va * vb).sqrt()
}

fn top(m: &HashMap<String, f64>, n: usize) -> Vec<String> {
    let mut v: Vec<(&String, &f64)> = m.iter().collect();
    v.sort_by(|a, b| b.1.total_cmp(a.1).then(a.0.cmp(b.0)));
    v.into_iter().take(n).map(|(k, _)| k.clone()).collect()
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [ours, theirs] = args.as_slice() else {
        return Err("usage: vignette_ranking OURS.csv morris_r3pg.csv".into());
    };
    let ours = column(ours, "factor", "mu_star")?;
    let theirs = column(theirs, "parameter", "mu.star")?;
    let mut both: Vec<&String> =
        ours.keys().filter(|k| ours[*k] > 0.0 && theirs.get(*k).is_some_and(|v| *v > 0.0)).collect();
    both.sort();
    let a: Vec<f64> = both.iter().map(|k| ours[*k]).collect();
    let b: Vec<f64> = both.iter().map(|k| theirs[*k]).collect();
    println!(
        "factors non-zero in threepg: {}, in the vignette: {}, in both: {}",
        ours.values().filter(|v| **v > 0.0).count(),
        theirs.values().filter(|v| **v > 0.0).count(),
        both.len()
    );
    println!("Spearman rank correlation of mu* over those: {:.3}", spearman(&a, &b));
    let (t1, t2) = (top(&ours, 10), top(&theirs, 10));
    let common: Vec<&String> = t1.iter().filter(|k| t2.contains(k)).collect();
    println!("top 10 threepg:  {}", t1.join(", "));
    println!("top 10 vignette: {}", t2.join(", "));
    println!("top-10 overlap: {} ({})", common.len(), common.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", "));
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn spearman_of_known_rankings() {
        assert_eq!(super::ranks(&[3.0, 1.0, 3.0, 2.0]), [3.5, 1.0, 3.5, 2.0]);
        assert!((super::spearman(&[1.0, 2.0, 3.0], &[10.0, 20.0, 30.0]) - 1.0).abs() < 1e-15);
        assert!((super::spearman(&[1.0, 2.0, 3.0], &[3.0, 2.0, 1.0]) + 1.0).abs() < 1e-15);
        // d = (0, 1, -1, 0): 1 - 6 * 2 / (4 * 15) = 0.8
        assert!((super::spearman(&[1.0, 2.0, 3.0, 4.0], &[1.0, 3.0, 2.0, 4.0]) - 0.8).abs() < 1e-12);
    }
}
