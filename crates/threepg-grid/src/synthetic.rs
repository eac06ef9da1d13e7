//! A **synthetic** Swiss-like grid, for demonstrations, tests and benchmarks (the inputs of the
//! TrunX paper's Swiss case study are not public). It is made up, not measured: no cell says
//! anything about a real place.
//!
//! - Grid: 1 km cells of the Swiss LV95 grid (EPSG:2056), E 2,485,000–2,834,000 m and
//!   N 1,075,000–1,296,000 m (349 × 221 cells); the cells inside a coarse outline of
//!   Switzerland (about 40 vertices) below 2,000 m that score highest on a smooth "forest"
//!   field are forest, exactly 18,745 of them, as in the paper; the others are masked.
//! - Altitude: a smooth relief between 300 and 2,500 m: a plateau at about 450 m, the Jura
//!   in the north-west, the Alps rising south-east of a line from Lake Geneva to Lake
//!   Constance, and ridges of a few hundred metres.
//! - Site: latitude from N (46.9511° at N = 1,200,000 m, 111.32 km per degree); soil class 1–4
//!   and available soil water (asw_max 80–220 mm, asw_i = asw_max, asw_min 0) from smooth
//!   fields; fertility 0.2–0.95, falling with altitude.
//! - Climate: the built-in example's monthly normal (Solling, 508 m) moved to each cell's
//!   altitude: temperatures −0.0065 K m⁻¹, precipitation +0.06 % m⁻¹ (factor 0.5–2.5), frost
//!   days `days / (1 + exp(tmp_min / 2 °C))` (the model's days of the month), solar radiation
//!   unchanged; the same year
//!   repeated from 2000 to 2027 (336 months).
//! - Stand ([`stand`]): the example's *Picea abies* parameters, planted in January 1998 at
//!   2,500 trees/ha (stem 1, root 0.5, foliage 0.5 Mg ha⁻¹), simulated from age 2 (2000-01) to
//!   30 (2027-12), not thinned.
//! - Draws ([`draws`]): illustrative parameter sets (alphaCx, pFS2 and pFS20 within ±10 % of
//!   the example's values, on a Halton sequence), not a posterior.
//!
//! [`Synthetic::swiss`]`(k)` keeps every `k`-th row and column: `k = 1` is the full grid
//! (18,745 forest cells), `k = 8` the built-in demo (about 300 forest cells).

use crate::cell::{CellData, Stand};
use crate::draws::DrawSet;
use crate::grid::{Attr, Coord, Crs, Grid, Layout};
use crate::source::GridSource;
use crate::GridError;
use std::ops::Range;
use threepg_batch::ParameterTable;
use threepg_core::example::CLIMATE_NORMAL;
use threepg_core::YearMonth;
use threepg_io::{Table, Tables};

/// Forest cells of the full grid.
pub const FOREST_CELLS: usize = 18_745;
const NX: usize = 349;
const NY: usize = 221;
const E0: f64 = 2_485_500.0;
const N0: f64 = 1_295_500.0;
/// First simulated month, and months simulated.
const FROM: YearMonth = YearMonth { year: 2000, month: 1 };
const MONTHS: usize = 336;
/// The example's altitude, where its climate normal was measured (m).
const REFERENCE_ALTITUDE: f64 = 508.0;

/// A coarse outline of Switzerland in kilometres (LV95 E − 2,000 km, N).
const OUTLINE: [(f64, f64); 40] = [
    (485.0, 1113.0),
    (500.0, 1108.0),
    (510.0, 1125.0),
    (520.0, 1130.0),
    (555.0, 1137.0),
    (560.0, 1095.0),
    (578.0, 1080.0),
    (600.0, 1085.0),
    (633.0, 1086.0),
    (660.0, 1100.0),
    (680.0, 1120.0),
    (700.0, 1115.0),
    (690.0, 1090.0),
    (705.0, 1075.0),
    (722.0, 1077.0),
    (730.0, 1095.0),
    (760.0, 1120.0),
    (790.0, 1130.0),
    (805.0, 1125.0),
    (830.0, 1165.0),
    (833.0, 1190.0),
    (825.0, 1205.0),
    (810.0, 1215.0),
    (760.0, 1225.0),
    (760.0, 1245.0),
    (756.0, 1260.0),
    (745.0, 1275.0),
    (710.0, 1285.0),
    (690.0, 1296.0),
    (670.0, 1282.0),
    (640.0, 1270.0),
    (611.0, 1267.0),
    (590.0, 1260.0),
    (573.0, 1252.0),
    (565.0, 1235.0),
    (547.0, 1212.0),
    (520.0, 1180.0),
    (505.0, 1160.0),
    (495.0, 1140.0),
    (485.0, 1120.0),
];

/// LV95 E, N (m) as the outline's and the fields' kilometres: E − 2,000 km, N.
fn km(e: f64, n: f64) -> (f64, f64) {
    ((e - 2_000_000.0) / 1000.0, n / 1000.0)
}

fn inside(e: f64, n: f64) -> bool {
    let mut inside = false;
    let mut previous = OUTLINE[OUTLINE.len() - 1];
    for &(xi, yi) in &OUTLINE {
        let (xj, yj) = previous;
        if (yi > n) != (yj > n) && e < (xj - xi) * (n - yi) / (yj - yi) + xi {
            inside = !inside;
        }
        previous = (xi, yi);
    }
    inside
}

fn smoothstep(a: f64, b: f64, x: f64) -> f64 {
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Altitude (m) at E, N (km).
fn altitude(e: f64, n: f64) -> f64 {
    // signed distance (km) south-east of the alpine front, Lake Geneva to Lake Constance
    let (ax, ay, bx, by): (f64, f64, f64, f64) = (560.0, 1140.0, 750.0, 1245.0);
    let len = ((bx - ax) * (bx - ax) + (by - ay) * (by - ay)).sqrt();
    let d = ((bx - ax) * (ay - n) - (by - ay) * (ax - e)) / len;
    let alps = 1700.0 * smoothstep(-10.0, 55.0, d);
    // the Jura: a ridge from (500, 1150) to (620, 1262)
    let (jx, jy, kx, ky): (f64, f64, f64, f64) = (500.0, 1150.0, 620.0, 1262.0);
    let jl = ((kx - jx) * (kx - jx) + (ky - jy) * (ky - jy)).sqrt();
    let dj = ((kx - jx) * (jy - n) - (ky - jy) * (jx - e)) / jl;
    let jura = 550.0 * (-(dj + 8.0) * (dj + 8.0) / (2.0 * 9.0 * 9.0)).exp();
    let ridges = 260.0 * (e / 7.3).sin() * (n / 5.1).sin() * smoothstep(-5.0, 30.0, d);
    let hills = 80.0 * (e / 11.0 + n / 13.0).sin();
    (450.0 + alps + jura + ridges + hills).clamp(300.0, 2500.0)
}

fn forest_score(e: f64, n: f64) -> f64 {
    (e / 9.7).sin() * (n / 6.3).cos() + 0.6 * (e / 3.1 + n / 4.7).sin() + 0.4 * (n / 2.3 - e / 5.9).cos()
}

/// The synthetic grid as a [`GridSource`] (see the module documentation).
#[derive(Debug, Clone)]
pub struct Synthetic {
    grid: Grid,
    /// Per kept cell: E, N (m), and whether it is forest.
    cells: Vec<(f64, f64, bool)>,
}

impl Synthetic {
    /// The grid keeping every `step`-th row and column of the 1 km grid (1: all).
    pub fn swiss(step: usize) -> Synthetic {
        let step = step.max(1);
        // forest: the best-scoring cells of the full grid inside the outline, below 2,000 m
        let mut candidates: Vec<(f64, usize)> = Vec::new();
        for r in 0..NY {
            for c in 0..NX {
                let (e, n) = km(E0 + 1000.0 * c as f64, N0 - 1000.0 * r as f64);
                if inside(e, n) && altitude(e, n) < 2000.0 {
                    candidates.push((forest_score(e, n), r * NX + c));
                }
            }
        }
        candidates.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        let mut forest = vec![false; NX * NY];
        for &(_, k) in candidates.iter().take(FOREST_CELLS) {
            forest[k] = true;
        }
        let rows: Vec<usize> = (0..NY).step_by(step).collect();
        let cols: Vec<usize> = (0..NX).step_by(step).collect();
        let mut cells = Vec::with_capacity(rows.len() * cols.len());
        for &r in &rows {
            for &c in &cols {
                cells.push((E0 + 1000.0 * c as f64, N0 - 1000.0 * r as f64, forest[r * NX + c]));
            }
        }
        let coord = |name: &str, values: Vec<f64>, standard: &str, long: &str| Coord {
            name: name.to_string(),
            values,
            attributes: vec![
                ("standard_name".into(), Attr::Text(standard.into())),
                ("long_name".into(), Attr::Text(long.into())),
                ("units".into(), Attr::Text("m".into())),
            ],
        };
        let grid = Grid {
            layout: Layout::Regular {
                x: coord(
                    "x",
                    cols.iter().map(|&c| E0 + 1000.0 * c as f64).collect(),
                    "projection_x_coordinate",
                    "Easting (LV95)",
                ),
                y: coord(
                    "y",
                    rows.iter().map(|&r| N0 - 1000.0 * r as f64).collect(),
                    "projection_y_coordinate",
                    "Northing (LV95)",
                ),
            },
            crs: Some(Crs {
                name: "crs".into(),
                attributes: vec![
                    ("grid_mapping_name".into(), Attr::Text("oblique_mercator".into())),
                    ("epsg_code".into(), Attr::Text("EPSG:2056".into())),
                    ("long_name".into(), Attr::Text("CH1903+ / LV95".into())),
                ],
                epsg: Some(2056),
            }),
            site: vec!["latitude", "altitude", "soil_class", "asw_i", "asw_min", "asw_max"],
            species: vec!["fertility"],
            climate: vec!["tmp_min", "tmp_max", "prcp", "srad", "frost_days"],
            months: Some((FROM, MONTHS)),
            attributes: vec![
                ("title".into(), Attr::Text("threepg's synthetic Swiss-like grid".into())),
                (
                    "comment".into(),
                    Attr::Text(
                        "SYNTHETIC: made-up relief, soils and climate (the built-in example's climate normal moved \
                         by lapse rates) on the LV95 1 km grid; not data about any real place"
                            .into(),
                    ),
                ),
            ],
        };
        Synthetic { grid, cells }
    }

    /// The values of a forest cell at E, N (m).
    fn data(e_m: f64, n_m: f64) -> CellData {
        let (e, n) = km(e_m, n_m);
        let alt = altitude(e, n);
        let soil = ((((e / 23.0 + 1.3).sin() * (n / 17.0).cos()) + 1.0) / 2.0 * 4.0).floor().clamp(0.0, 3.0) + 1.0;
        let asw_max = (120.0 + 25.0 * soil + 40.0 * (n / 19.0).sin() - 0.02 * (alt - 450.0)).clamp(80.0, 220.0);
        let fertility = (0.85 - 0.00018 * (alt - 400.0) + 0.1 * (e / 31.0).sin() * (n / 29.0).cos()).clamp(0.2, 0.95);
        let latitude = 46.9511 + (n_m - 1_200_000.0) / 111_320.0;
        let dz = alt - REFERENCE_ALTITUDE;
        let rain = (1.0 + 0.0006 * dz).clamp(0.5, 2.5);
        let mut climate: Vec<Vec<f64>> = (0..5).map(|_| Vec::with_capacity(MONTHS)).collect();
        for i in 0..MONTHS {
            let month = FROM.plus(i as i64);
            let m = month.month as usize - 1;
            let tmin = CLIMATE_NORMAL[0][m] - 0.0065 * dz;
            climate[0].push(tmin);
            climate[1].push(CLIMATE_NORMAL[1][m] - 0.0065 * dz);
            climate[2].push(CLIMATE_NORMAL[3][m] * rain);
            climate[3].push(CLIMATE_NORMAL[4][m]);
            climate[4].push(threepg_core::constants::DAYS_IN_MONTH[m] / (1.0 + (tmin / 2.0).exp()));
        }
        CellData {
            site: vec![latitude, alt, soil, asw_max, 0.0, asw_max],
            species: vec![fertility],
            climate,
            climate_table: None,
        }
    }
}

impl GridSource for Synthetic {
    fn grid(&self) -> &Grid {
        &self.grid
    }

    fn read(&mut self, cells: Range<usize>) -> Result<Vec<Option<CellData>>, GridError> {
        Ok(self.cells[cells].iter().map(|&(e, n, forest)| forest.then(|| Synthetic::data(e, n))).collect())
    }
}

/// The stand of the synthetic grid (see the module documentation).
pub fn stand() -> Stand {
    let name = threepg_core::example::species().name;
    let site = Table::from_csv(
        "site.csv (synthetic grid)",
        "latitude,altitude,soil_class,asw_i,asw_min,asw_max,from,to\n47,500,3,150,0,150,2000-01,2027-12\n",
    )
    .expect("valid table");
    let species = Table::from_csv(
        "species.csv (synthetic grid)",
        &format!(
            "species,planted,fertility,stems_n,biom_stem,biom_root,biom_foliage\n{name},1998-01,0.7,2500,1,0.5,0.5\n"
        ),
    )
    .expect("valid table");
    let example = Stand::example();
    let tables = Tables {
        site,
        species,
        climate: Table { source: "climate (per cell)".into(), headers: vec![], rows: vec![] },
        thinning: None,
        parameters: example.tables.parameters,
        size_dist: None,
    };
    Stand { tables, settings: threepg_core::Settings::default(), prepare: Default::default() }
}

/// `n` illustrative draws: alphaCx, pFS2 and pFS20 within ±10 % of the example's values, on
/// the Halton sequence of bases 2, 3 and 5 (from its second point).
pub fn draws(n: usize) -> DrawSet {
    let p = threepg_core::example::parameters();
    let centre = [p.alphaCx, p.pFS2, p.pFS20];
    let halton = |mut i: usize, base: usize| {
        let (mut f, mut r) = (1.0, 0.0);
        while i > 0 {
            f /= base as f64;
            r += f * (i % base) as f64;
            i /= base;
        }
        r
    };
    let rows: Vec<Vec<f64>> =
        (1..=n).map(|i| centre.iter().zip([2, 3, 5]).map(|(&c, b)| c * (0.9 + 0.2 * halton(i, b))).collect()).collect();
    DrawSet::Sets(ParameterTable::new(&["alphaCx", "pFS2", "pFS20"], None, rows).expect("known parameters"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_full_grid_has_the_papers_forest_cells_and_a_relief_in_range() {
        let mut g = Synthetic::swiss(1);
        assert_eq!(g.grid().n_cells(), NX * NY);
        let all = g.read(0..NX * NY).unwrap();
        let forest: Vec<&CellData> = all.iter().flatten().collect();
        assert_eq!(forest.len(), FOREST_CELLS);
        let alt: Vec<f64> = forest.iter().map(|d| d.site[1]).collect();
        assert!(alt.iter().all(|a| (300.0..2000.0).contains(a)));
        assert!(alt.iter().any(|&a| a < 500.0) && alt.iter().any(|&a| a > 1500.0));
        assert!(forest.iter().all(|d| (1.0..=4.0).contains(&d.site[2]) && d.site[2].fract() == 0.0));
    }

    #[test]
    fn the_demo_is_every_eighth_row_and_column_of_the_full_grid() {
        let mut small = Synthetic::swiss(8);
        let n = small.grid().n_cells();
        assert_eq!(n, NY.div_ceil(8) * NX.div_ceil(8));
        let forest = small.read(0..n).unwrap().iter().flatten().count();
        assert!((200..400).contains(&forest), "{forest}");
    }
}
