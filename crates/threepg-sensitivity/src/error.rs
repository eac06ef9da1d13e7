//! The errors of this crate: every bad argument is one of these, never a panic.

use thiserror::Error;

/// A bad argument to a sampler or an analyser, with the values that make it bad.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// A problem needs at least one factor.
    #[error("the problem has no factors")]
    NoFactors,
    /// Two factors have the same name.
    #[error("factor name `{name}` is used twice")]
    DuplicateFactor {
        /// The repeated name.
        name: String,
    },
    /// A factor's range is empty, reversed or not finite.
    #[error("factor `{factor}`: min ({min}) must be finite and less than max ({max})")]
    InvalidBounds {
        /// The factor's name.
        factor: String,
        /// Its lower bound.
        min: f64,
        /// Its upper bound.
        max: f64,
    },
    /// A matrix was given a buffer of the wrong length, or ragged rows.
    #[error("matrix of {rows} x {cols} needs {} values, got {len}", rows * cols)]
    MatrixShape {
        /// Rows asked for.
        rows: usize,
        /// Columns asked for.
        cols: usize,
        /// Values given.
        len: usize,
    },
    /// Two inputs that must agree in size do not.
    #[error("{what}: expected {expected}, found {found}")]
    ShapeMismatch {
        /// Which size (e.g. "design columns (one per factor)").
        what: &'static str,
        /// The size the other inputs imply.
        expected: usize,
        /// The size given.
        found: usize,
    },
    /// A count argument is below its minimum (levels, trajectories, sample size, resamples).
    #[error("{what} must be at least {min}, got {value}")]
    TooSmall {
        /// Which argument.
        what: &'static str,
        /// Its least allowed value.
        min: usize,
        /// The value given.
        value: usize,
    },
    /// The Morris grid jump must be between 1 and `levels - 1` grid steps.
    #[error("the grid jump ({jump} steps) must be between 1 and levels - 1 = {}", levels - 1)]
    InvalidJump {
        /// The jump in grid steps.
        jump: usize,
        /// The number of levels.
        levels: usize,
    },
    /// The pool of candidate trajectories must hold at least the trajectories to keep.
    #[error("cannot select {select} trajectories out of a pool of {pool}")]
    PoolTooSmall {
        /// Candidates.
        pool: usize,
        /// Trajectories to keep.
        select: usize,
    },
    /// A Morris design whose rows are not one-at-a-time trajectories.
    #[error("Morris design, trajectory {trajectory}, step {step}: {reason}")]
    NotATrajectory {
        /// Trajectory (0-based).
        trajectory: usize,
        /// Step within the trajectory (1-based: from row `step - 1` to row `step`).
        step: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// A confidence level outside (0, 1).
    #[error("confidence level must be in (0, 1), got {0}")]
    InvalidConfLevel(f64),
    /// After dropping non-finite outputs, too little is left to estimate anything.
    #[error("objective {objective}: only {valid} {unit} with finite outputs, at least {min} needed")]
    TooFewValid {
        /// The objective (output column, 0-based).
        objective: usize,
        /// Trajectories or base rows left.
        valid: usize,
        /// What `valid` counts ("trajectories", "base rows", "points").
        unit: &'static str,
        /// The least needed.
        min: usize,
    },
    /// The Sobol sequence's direction numbers cover fewer dimensions than asked for.
    #[error("the Sobol sequence supports at most {max} dimensions (2 per factor), {dims} asked for")]
    TooManyDimensions {
        /// Dimensions asked for.
        dims: usize,
        /// Dimensions available.
        max: usize,
    },
    /// More points asked for than the 32-bit Sobol sequence has.
    #[error("the Sobol sequence has at most 2^32 points, {0} asked for")]
    SequenceExhausted(u64),
    /// A Sobol design whose rows are not in SALib's Saltelli layout.
    #[error("Saltelli design, base row {base_row}: the AB/BA rows of factor {factor} are not A and B with that factor's column swapped")]
    NotASaltelliBlock {
        /// Base point (0-based block index).
        base_row: usize,
        /// Factor (0-based).
        factor: usize,
    },
}
