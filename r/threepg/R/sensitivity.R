# Global sensitivity analysis of a stand (threepg-stand-sensitivity, as `threepg sensitivity`
# runs it): the options go to Rust as one list, the result comes back as columns.

#' @title Global sensitivity analysis of a 3-PG stand: Morris, Sobol or DGSM
#'
#' @description Which parameters, initial stocks or site values matter for an output or for the fit to
#' observations: samples the factors over their ranges, runs the stand at every point on all
#' cores (the batch engine, or exact reverse-mode gradients for DGSM) and analyses the design as
#' SALib does. The same computation, results and notes as \code{threepg sensitivity morris|sobol|dgsm}
#' (threepg's docs/sensitivity.md).
#' @param site,species,climate,thinning,parameters,size_dist,settings,first_call,correct as for
#'   \code{\link{run_3PG}}.
#' @param factors data frame \code{param_name, default, min, max} (as r3PG's vignette's
#'   \code{param_solling.csv}): rows with a range are the factors (parameters, \code{size_dist}
#'   coefficients, \code{initial:biom_stem}, \code{site:asw_i}, \code{err_VARIABLE} standard
#'   deviations), rows without one set a fixed value.
#' @param method \code{"morris"} (elementary effects), \code{"sobol"} (first- and total-order
#'   indices, Saltelli 2010 and Jansen 1999) or \code{"dgsm"} (derivative-based measures and the
#'   upper bound of the total index).
#' @param objective one or more of \code{"loglik"}, \code{"loglik:each"}, \code{"loglik:VARIABLE"},
#'   \code{"NAME[:SPECIES]@@WHEN"} (\code{WHEN}: \code{last}, \code{first}, \code{YYYY-MM}),
#'   \code{"mean:NAME@@A..B"} or \code{"sum:NAME@@A..B/STEP"}.
#' @param observations for the log-likelihood: a data frame \code{date} (\code{YYYY-MM}), optional
#'   \code{species}, one column per observed variable.
#' @param sigma named vector of standard deviations of observed variables, besides the
#'   \code{err_} rows of \code{factors}.
#' @param trajectories,levels,jump,pool Morris: trajectories, grid levels, jump in grid steps
#'   (default \code{levels / 2}), and the pool out of which the most dispersed trajectories are kept.
#' @param n Sobol: base points (default 1024, ideally a power of two); DGSM: points (default 1000).
#' @param second_order Sobol: also the rows for second-order indices.
#' @param sampling DGSM: a scrambled Sobol sequence or independent uniform points.
#' @param seed seed of the design and the bootstrap: the same seed gives the same result on any
#'   machine and thread count.
#' @param resamples,conf_level the bootstrap of the confidence intervals.
#' @param math \code{"exact"} (every run bit for bit as r3PG) or \code{"fast"} (vector
#'   exp/log/pow, within 1e-12).
#' @param strict an error when an objective is not finite at some point, instead of dropping the
#'   point (a trajectory, a Saltelli block) and saying how many.
#' @param allow_outside_defaults accept a factor whose default lies outside its range (a warning):
#'   the methods never use a factor's default.
#' @return A data.frame with one row per objective and factor: \code{objective}, \code{factor},
#' then \code{mu, mu_star, sigma, mu_star_conf} (Morris), \code{S1, S1_conf, ST, ST_conf}
#' (Sobol) or \code{nu, nu_scaled, ST_upper} (DGSM). Points dropped and factors with no effect at
#' any point (with the reason when it is known) are reported as messages.
#' @examples
#' ex <- example_stand()
#' factors <- data.frame(param_name = c("alphaCx", "pFS20", "cVPD"), default = c(0.05, 0.15, 5),
#'                       min = c(0.03, 0.1, 2), max = c(0.07, 0.3, 8))
#' sensitivity_3PG(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters,
#'                 settings = ex$settings, factors = factors, method = "morris",
#'                 objective = "biom_stem@@last", trajectories = 10, levels = 6)
#' @export
sensitivity_3PG <- function(site, species, climate, thinning = NULL, parameters = NULL, size_dist = NULL,
                            settings = list(), factors, method = c("morris", "sobol", "dgsm"),
                            objective = "loglik", observations = NULL, sigma = NULL,
                            trajectories = 1000, levels = 20, jump = NULL, pool = NULL,
                            n = NULL, second_order = FALSE, sampling = c("sobol", "uniform"),
                            seed = 0, resamples = 1000, conf_level = 0.95, math = c("exact", "fast"),
                            strict = FALSE, allow_outside_defaults = FALSE, first_call = FALSE,
                            correct = NULL) {
  method <- match.arg(method)
  sampling <- match.arg(sampling)
  math <- match.arg(math)
  tables <- .tables(site, species, climate, thinning, parameters, size_dist, settings)
  sigma <- .sigma(sigma)
  if (!is.character(objective) || length(objective) == 0) {
    stop("objective: one or more texts such as \"loglik\" or \"biom_stem@last\" are needed", call. = FALSE)
  }
  options <- list(
    method = method, objective = objective,
    sigma_names = as.character(names(sigma)), sigma_values = as.double(sigma),
    trajectories = .number(trajectories, "trajectories"), levels = .number(levels, "levels"),
    jump = .number(jump, "jump"), pool = .number(pool, "pool"), n = .number(n, "n"),
    second_order = isTRUE(second_order), sampling = sampling, seed = .number(seed, "seed"),
    resamples = .number(resamples, "resamples"), conf_level = .number(conf_level, "conf_level"),
    math = math, strict = isTRUE(strict), allow_outside_defaults = isTRUE(allow_outside_defaults),
    first_call = isTRUE(first_call), correct = .correct(correct)
  )
  out <- .rust(function() .Call(wrap__threepg_sensitivity, tables, .columns(factors, "factors"),
                                .columns(observations, "observations"), options))
  .warn(out$warnings)
  .note(out$notes)
  as.data.frame(out$table, stringsAsFactors = FALSE, check.names = FALSE)
}
