//! The built-in example: a Norway spruce (*Picea abies*) stand on a central-European
//! mountain site, written by us from published figures.
//!
//! - Parameters: the *Picea abies* values of the r3PG vignette's Solling calibration (Trotsiuk
//!   et al. 2020), rounded to four significant digits, with the 3-PGmix crown and volume
//!   allometry of the Forrester et al. (2021) spruce set.
//! - Site: the Solling spruce site of the PROFOUND database (Reyer et al. 2020): 51.76 °N,
//!   508 m, clay-loam soil, 160 mm of available soil water.
//! - Climate: a monthly climate normal (12 values per variable) computed from the 1960–2013
//!   Solling series; r3PG repeats a 12-month table over every year of the run.
//! - Stand: a 30-year-old stand of 1500 trees/ha, simulated from 2000 to 2029, thinned at ages
//!   40 and 50.

use crate::catalogue::{Parameters, SizeDist};
use crate::inputs::{Climate, Inputs, Settings, Site, Species, Thinning, YearMonth};

/// Monthly climate normal, January to December: (tmp_min, tmp_max, tmp_ave °C, prcp mm,
/// srad MJ m⁻² d⁻¹, frost days, vpd_day mbar).
pub const CLIMATE_NORMAL: [[f64; 12]; 7] = [
    [-3.75, -3.44, -1.11, 2.04, 6.00, 8.77, 10.73, 10.67, 7.93, 4.44, 0.57, -2.58],
    [0.58, 1.74, 5.61, 10.79, 15.58, 18.38, 20.03, 19.96, 16.00, 10.90, 5.01, 1.41],
    [-1.52, -0.97, 1.96, 6.08, 10.54, 13.31, 15.04, 14.87, 11.52, 7.42, 2.74, -0.52],
    [107.36, 84.25, 88.04, 71.49, 85.59, 90.43, 97.34, 93.49, 86.86, 85.93, 102.09, 120.19],
    [0.97, 2.95, 6.13, 10.93, 14.62, 15.61, 14.97, 12.85, 8.19, 4.16, 1.38, 0.60],
    [23.07, 21.37, 18.06, 9.35, 1.22, 0.09, 0.00, 0.00, 0.09, 3.83, 12.15, 21.63],
    [0.86, 1.10, 1.76, 2.97, 4.22, 4.95, 5.35, 5.29, 3.78, 2.34, 1.19, 0.85],
];

/// First and last simulated month of the example.
pub const FROM: YearMonth = YearMonth { year: 2000, month: 1 };
/// Last simulated month of the example.
pub const TO: YearMonth = YearMonth { year: 2029, month: 12 };

/// The *Picea abies* parameters of the example.
pub fn parameters() -> Parameters<f64> {
    let mut p = Parameters::defaults();
    p.pFS2 = 0.3636;
    p.pFS20 = 0.1394;
    p.aWS = 0.06985;
    p.nWS = 2.433;
    p.pRx = 0.3527;
    p.pRn = 0.1473;
    p.gammaF1 = 0.0001074;
    p.gammaF0 = 0.0001024;
    p.tgammaF = 22.18;
    p.gammaR = 0.0001274;
    p.leafgrow = 0.0;
    p.leaffall = 0.0;
    p.Tmin = -4.239;
    p.Topt = 19.1;
    p.Tmax = 36.13;
    p.kF = 1.0;
    p.SWconst = 0.7;
    p.SWpower = 9.0;
    p.fCalpha700 = 1.403;
    p.fCg700 = 0.2931;
    p.m0 = 0.01286;
    p.fN0 = 0.6422;
    p.fNn = 1.268;
    p.MaxAge = 374.9;
    p.nAge = 2.116;
    p.rAge = 0.1256;
    p.gammaN1 = 0.5084;
    p.gammaN0 = 0.01958;
    p.tgammaN = 21.64;
    p.ngammaN = 0.01476;
    p.wSx1000 = 288.8;
    p.thinPower = 1.028;
    p.mF = 0.01007;
    p.mR = 0.01659;
    p.mS = 0.03921;
    p.SLA0 = 3.368;
    p.SLA1 = 4.083;
    p.tSLA = 8.401;
    p.k = 0.3601;
    p.fullCanAge = 18.08;
    p.MaxIntcptn = 0.1366;
    p.LAImaxIntcptn = 4.007;
    p.cVPD = 5.0;
    p.alphaCx = 0.07182;
    p.Y = 0.5021;
    p.MinCond = 0.01259;
    p.MaxCond = 0.01973;
    p.LAIgcx = 2.529;
    p.CoeffCond = 0.02688;
    p.BLcond = 0.001158;
    p.RGcGw = 0.66;
    p.D13CTissueDif = 2.0;
    p.aFracDiffu = 4.4;
    p.bFracRubi = 27.0;
    p.fracBB0 = 0.591;
    p.fracBB1 = 0.171;
    p.tBB = 27.46;
    p.rhoMin = 0.243;
    p.rhoMax = 0.4561;
    p.tRho = 86.21;
    p.crownshape = 3.0;
    p.aH = 1.636;
    p.nHB = 0.7342;
    p.nHC = 0.0744;
    p.aV = 0.000115;
    p.nVB = 2.31;
    p.nVH = 0.33;
    p.nVBH = 0.0;
    p.aK = 0.63;
    p.nKB = 0.64;
    p.nKH = 0.0;
    p.nKC = -0.069;
    p.nKrh = 0.067;
    p.aHL = 35.18;
    p.nHLB = 27.18;
    p.nHLL = 0.0;
    p.nHLC = -0.005;
    p.nHLrh = 0.0;
    p.Qa = -90.0;
    p.Qb = 0.8;
    p.gDM_mol = 24.0;
    p.molPAR_MJ = 2.3;
    p
}

/// The site of the example.
pub fn site() -> Site<f64> {
    Site { latitude: 51.76, altitude: 508.0, soil_class: 3, asw_i: 150.0, asw_min: 0.0, asw_max: 160.0, from: FROM }
}

/// The stand of the example (one cohort) with its thinning schedule.
pub fn species() -> Species<f64> {
    let event = |age, stems_n| Thinning { age, stems_n, stem: 1.0, root: 1.0, foliage: 1.0 };
    Species {
        name: "Picea abies".to_string(),
        planted: YearMonth { year: 1970, month: 1 },
        fertility: 0.5,
        stems_n: 1500.0,
        biom_stem: 80.0,
        biom_root: 30.0,
        biom_foliage: 14.0,
        parameters: parameters(),
        size_dist: SizeDist::defaults(),
        thinning: vec![event(40.0, 900.0), event(50.0, 650.0)],
    }
}

/// The monthly climate of every simulated month (the normal repeated each year, as r3PG does
/// with a 12-row table; CO2 350 ppm and δ13C −7.1 ‰ as r3PG's defaults).
pub fn climate() -> Climate<f64> {
    let n = (TO.index() - FROM.index() + 1) as usize;
    let col =
        |k: usize| (0..n).map(|i| CLIMATE_NORMAL[k][FROM.plus(i as i64).month as usize - 1]).collect::<Vec<f64>>();
    Climate {
        tmp_min: col(0),
        tmp_max: col(1),
        tmp_ave: col(2),
        prcp: col(3),
        srad: col(4),
        frost_days: col(5),
        vpd_day: col(6),
        co2: vec![350.0; n],
        d13catm: vec![-7.1; n],
    }
}

/// The complete example with r3PG's default settings (3-PGpjs).
pub fn inputs() -> Inputs<f64> {
    Inputs { site: site(), species: vec![species()], climate: climate().into(), settings: Settings::default() }
}
