#' @title threepg: the 3-PG forest growth model as r3PG computes it
#'
#' @description \code{\link{run_3PG}} takes r3PG 0.1.7's arguments and returns its objects, computed bit for
#' bit as r3PG does, in a fraction of its time; \code{\link{run_3PG_batch}} runs many parameter sets
#' on all cores; \code{\link{grad_3PG}} and \code{\link{loglik_3PG}} give exact gradients;
#' \code{\link{sensitivity_3PG}} runs Morris, Sobol and DGSM screening; \code{\link{calibrate_3PG}}
#' fits parameters to observations (L-BFGS or Adam estimates, NUTS or DEzs posterior draws, one or
#' several stands). Every function that runs
#' the model takes \code{correct} for the corrections of r3PG's behaviours.
#' Nothing of the model is in R: the package converts its arguments, calls the Rust library
#' threepg (its crates threepg-io, threepg-batch, threepg-diff, threepg-stand-sensitivity and threepg-stand-calibration, the
#' ones the \code{threepg} command line uses, so the checks and messages are the same), and
#' converts the result.
#' @details Differences from r3PG, all deliberate: the inputs are always checked (\code{check_input} is
#' accepted and ignored), more strictly than r3PG checks them, and errors name the table, row
#' and column; outputs that r3PG leaves undefined (the Weibull outputs without
#' \code{correct_bias = 1}, uninitialised memory in r3PG) are NaN, so the long table leaves them
#' out; \code{first_call = TRUE} reproduces r3PG's very first call in a session, which redoes the
#' size correction once (r3PG keeps a static flag; later calls, and so every calibration loop,
#' match the default).
#'
#' Notes of \code{R CMD check --no-manual} (two, both expected): \emph{installed size} (the
#' shared library holds the compiled Rust model, its batch engine, its differentiation and the
#' sensitivity and calibration methods, about 24 Mb); \emph{checking should be performed on sources prepared by R CMD build} (the package is
#' checked and installed from the project tree, because its Rust glue crate in \code{src/rust}
#' depends on the project's crates by path). The package needs Cargo and rustc to build
#' (SystemRequirements).
#' @useDynLib threepg, .registration = TRUE
"_PACKAGE"
