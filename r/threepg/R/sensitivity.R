# Global sensitivity analysis of a stand (threepg-stand-sensitivity, as `threepg sensitivity`
# runs it): the options go to Rust as one list, the result comes back as columns.

#' Morris, Sobol or DGSM sensitivity of outputs or the log-likelihood to the factors' ranges.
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
