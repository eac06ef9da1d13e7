//! The statistics as GeoTIFF rasters, for a regular `y × x` grid with an EPSG code: one file
//! per output (variable, species, month), one float64 band per statistic (`q5`, `q50`, `q95`,
//! `mean`, `sd`, named in the GDAL metadata), north up, NaN where a cell has no data
//! (`GDAL_NODATA = nan`). The georeferencing is GeoTIFF's pixel scale, tie point and
//! `ProjectedCSTypeGeoKey` (or `GeographicTypeGeoKey` for a geographic CRS) with
//! `PixelIsArea`.

use super::{GridSink, OutputLayout};
use crate::grid::Layout;
use crate::{CellStats, GridError};
use std::io::Cursor;
use tiff::encoder::colortype::Gray64Float;
use tiff::encoder::TiffEncoder;
use tiff::tags::{ExtraSamples, Tag};

/// GeoTIFF rasters of a grid run, kept in memory (the grid's cells × statistics × outputs).
#[derive(Default)]
pub struct GeoTiffSink {
    layout: Option<OutputLayout>,
    /// Per output: `[statistic][row][column]`.
    rasters: Vec<Vec<f64>>,
    /// Columns, rows, and whether the rows run south to north (then written reversed).
    shape: (usize, usize, bool),
}

/// EPSG codes of geographic (latitude, longitude) CRSs that GeoTIFF marks as such.
const GEOGRAPHIC: [u32; 5] = [4326, 4258, 4269, 4230, 4283];

fn spacing(name: &str, v: &[f64]) -> Result<f64, GridError> {
    if v.len() < 2 {
        return Err(GridError::Input(format!("GeoTIFF: the grid has a single `{name}`: the cell size is unknown")));
    }
    let step = (v[v.len() - 1] - v[0]) / (v.len() - 1) as f64;
    let even = v.windows(2).all(|w| ((w[1] - w[0]) - step).abs() <= 1e-6 * step.abs());
    if !even || step == 0.0 {
        return Err(GridError::Input(format!(
            "GeoTIFF: `{name}` is not evenly spaced; a GeoTIFF needs a regular grid"
        )));
    }
    Ok(step)
}

impl GridSink for GeoTiffSink {
    fn begin(&mut self, layout: &OutputLayout) -> Result<(), GridError> {
        let Layout::Regular { x, y } = &layout.grid.layout else {
            return Err(GridError::Input("GeoTIFF needs a regular y × x grid, not a list of cells".into()));
        };
        if layout.grid.crs.as_ref().and_then(|c| c.epsg).is_none() {
            return Err(GridError::Input(
                "GeoTIFF needs the grid's CRS as an EPSG code (a grid_mapping with epsg_code = \"EPSG:NNNN\" or a WKT \
                 with its EPSG id)"
                    .into(),
            ));
        }
        spacing(&x.name, &x.values)?;
        let dy = spacing(&y.name, &y.values)?;
        if layout.stats.is_empty() {
            return Err(GridError::Input("GeoTIFF: no statistic to write (ask for quantiles or the mean)".into()));
        }
        let (nx, ny) = (x.values.len(), y.values.len());
        self.shape = (nx, ny, dy > 0.0);
        self.rasters = vec![vec![f64::NAN; layout.stats.len() * nx * ny]; layout.n_outputs()];
        self.layout = Some(layout.clone());
        Ok(())
    }

    fn write(&mut self, first: usize, cells: &[Option<CellStats>]) -> Result<(), GridError> {
        let layout = self.layout.as_ref().ok_or_else(|| GridError::Output("write before begin".into()))?;
        let n_stats = layout.stats.len();
        let (nx, ny, _) = self.shape;
        for (i, stats) in cells.iter().enumerate() {
            let Some(stats) = stats else { continue };
            let k = first + i;
            for (o, raster) in self.rasters.iter_mut().enumerate() {
                for s in 0..n_stats {
                    raster[(s * ny + k / nx) * nx + k % nx] = stats.values[o * n_stats + s];
                }
            }
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), GridError> {
        Ok(())
    }
}

impl GeoTiffSink {
    /// The rasters as GeoTIFF files: per output, its name (`biom_stem_2027-12`, with the
    /// species' index after the variable where the stand has several) and the file's bytes.
    pub fn files(&self) -> Result<Vec<(String, Vec<u8>)>, GridError> {
        let layout = self.layout.as_ref().ok_or_else(|| GridError::Output("no grid was run".into()))?;
        let Layout::Regular { x, y } = &layout.grid.layout else { unreachable!("checked in begin") };
        let epsg = layout.grid.crs.as_ref().and_then(|c| c.epsg).expect("checked in begin");
        let (nx, ny, south_up) = self.shape;
        let (dx, dy) = (spacing(&x.name, &x.values)?, spacing(&y.name, &y.values)?.abs());
        // the upper-left corner of the north-west cell
        let west = x.values[0].min(x.values[nx - 1]) - dx.abs() / 2.0;
        let north = y.values[0].max(y.values[ny - 1]) + dy / 2.0;
        let n_stats = layout.stats.len();
        let geographic = GEOGRAPHIC.contains(&epsg);
        let keys: Vec<u16> = vec![
            1,
            1,
            0,
            3, // version 1.1.0, three keys
            1024,
            0,
            1,
            if geographic { 2 } else { 1 }, // GTModelTypeGeoKey: projected or geographic
            1025,
            0,
            1,
            1, // GTRasterTypeGeoKey: PixelIsArea
            if geographic { 2048 } else { 3072 },
            0,
            1,
            epsg as u16, // the CRS's EPSG code
        ];
        if epsg > u16::MAX as u32 {
            return Err(GridError::Input(format!("GeoTIFF: EPSG code {epsg} does not fit a GeoKey")));
        }
        let metadata: String = layout
            .stats
            .iter()
            .enumerate()
            .map(|(s, name)| format!("<Item name=\"DESCRIPTION\" sample=\"{s}\" role=\"description\">{name}</Item>"))
            .collect();
        let metadata = format!("<GDALMetadata>{metadata}</GDALMetadata>");
        let mut out = Vec::new();
        for (v, var) in layout.variables.iter().enumerate() {
            for (t, month) in layout.months.iter().enumerate() {
                for s in 0..layout.species.len() {
                    let raster = &self.rasters[layout.output(v, t, s)];
                    // pixel-interleaved, north row first
                    let mut data = Vec::with_capacity(raster.len());
                    for row in 0..ny {
                        let r = if south_up { ny - 1 - row } else { row };
                        for c in 0..nx {
                            for b in 0..n_stats {
                                data.push(raster[(b * ny + r) * nx + c]);
                            }
                        }
                    }
                    let species = if layout.species.len() > 1 { format!("_{s}") } else { String::new() };
                    let name = format!("{}{species}_{month}", var.name());
                    out.push((name, encode(nx, ny, n_stats, &data, &keys, [dx.abs(), dy, west, north], &metadata)?));
                }
            }
        }
        Ok(out)
    }
}

fn encode(
    nx: usize,
    ny: usize,
    bands: usize,
    data: &[f64],
    keys: &[u16],
    [dx, dy, west, north]: [f64; 4],
    metadata: &str,
) -> Result<Vec<u8>, GridError> {
    let err = |e: tiff::TiffError| GridError::Output(format!("GeoTIFF: {e}"));
    let mut bytes = Cursor::new(Vec::new());
    {
        let mut tiff = TiffEncoder::new(&mut bytes).map_err(err)?;
        let mut image = tiff.new_image::<Gray64Float>(nx as u32, ny as u32).map_err(err)?;
        if bands > 1 {
            image.extra_samples(&vec![ExtraSamples::Unspecified; bands - 1]).map_err(err)?;
        }
        let dir = image.encoder();
        dir.write_tag(Tag::Unknown(33550), &[dx, dy, 0.0][..]).map_err(err)?;
        dir.write_tag(Tag::Unknown(33922), &[0.0, 0.0, 0.0, west, north, 0.0][..]).map_err(err)?;
        dir.write_tag(Tag::Unknown(34735), keys).map_err(err)?;
        dir.write_tag(Tag::Unknown(42112), metadata).map_err(err)?;
        dir.write_tag(Tag::Unknown(42113), "nan").map_err(err)?;
        image.write_data(data).map_err(err)?;
    }
    Ok(bytes.into_inner())
}
