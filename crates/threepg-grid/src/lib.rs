//! Spatial runs of 3-PG: every cell of a grid (its own site values and monthly climate) run
//! at every parameter draw (a parameter-set table or the posterior of `threepg calibrate`), and
//! per cell the quantiles, mean and standard deviation over the draws of chosen outputs at
//! chosen months, or every draw.
//!
//! The pieces, in the order of a run:
//! - [`Grid`]: the cells (a regular `y × x` grid with its coordinates and CRS, or a list of
//!   cells), which site, species and climate values they carry, and the climate's months.
//! - [`GridSource`]: reads the values of a block of cells (CSV tables by cell in
//!   [`source::tables`], CF NetCDF in `source::netcdf` with the `netcdf` feature, the synthetic
//!   Swiss-like grid in [`synthetic`]). A cell with no data (NaN, a fill value, a mask) is
//!   skipped and stays empty in the output.
//! - [`Stand`]: the stand folder's tables (settings, species, parameters, thinnings and the
//!   values that no cell overrides). Each cell's tables are the stand's with the cell's values
//!   written in, prepared by `threepg_io::prepare_with` exactly as `threepg run` prepares a
//!   folder: a cell's runs are bit for bit the runs of that cell's inputs.
//! - [`DrawSet`]: the parameter draws applied to every cell.
//! - [`run`]: block by block, the cells' runs on the batch engine's lanes and threads, reduced
//!   per cell ([`Request`], [`CellStats`]) and handed to a [`GridSink`] as each block completes
//!   (CSV in [`sink::csv`], NetCDF in `sink::netcdf`). Memory is bounded by one block.
//!
//! Results do not depend on the block size, the thread count, the lane width or a slice of
//! the cells run alone (`cells`): each run is computed as it would be alone, and the reduction
//! of a cell uses only that cell's runs, in draw order.
#![warn(missing_docs)]

mod cell;
pub mod cf;
mod draws;
mod grid;
mod runner;
pub mod sink;
pub mod source;
mod stats;
pub mod synthetic;

pub use cell::{CellData, PreparedStand, Stand, CLIMATE_OPTIONAL, CLIMATE_REQUIRED, SITE_VALUES, SPECIES_VALUES};
pub use draws::DrawSet;
pub use grid::{parse_cells, Attr, Coord, Crs, Grid, Layout};
pub use runner::{run, GridOptions, GridProgress, Pairing, Report};
pub use sink::{GridSink, OutputLayout};
pub use source::GridSource;
pub use stats::{CellStats, Request};

/// What went wrong in a grid run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GridError {
    /// Bad input: a file, variable, cell or option named in the message.
    #[error("{0}")]
    Input(String),
    /// An output could not be written.
    #[error("{0}")]
    Output(String),
    /// The batch engine refused the runs (a bug where the inputs were checked).
    #[error("{0}")]
    Batch(#[from] threepg_batch::BatchError),
    /// The generated kernel could not be made or run (no GPU, a compiler error).
    #[error("{0}")]
    Device(threepg_gpu::GpuError),
}

impl From<threepg_gpu::GpuError> for GridError {
    fn from(e: threepg_gpu::GpuError) -> Self {
        match e {
            threepg_gpu::GpuError::Batch(e) => GridError::Batch(e),
            e => GridError::Device(e),
        }
    }
}
