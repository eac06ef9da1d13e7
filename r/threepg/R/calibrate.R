# Calibration of a stand's (or several stands') parameters against observations
# (threepg-stand-calibration, as `threepg calibrate` runs it): the options go to Rust as one
# list, the results come back as columns.

# A stand for the Rust side: its label, its tables and its observations.
.stand <- function(label, site, species, climate, thinning = NULL, parameters = NULL, size_dist = NULL,
                   settings = list(), observations) {
  if (missing(observations) || is.null(observations)) {
    stop(sprintf("stands: stand `%s` has no observations", label), call. = FALSE)
  }
  list(label = label, tables = .tables(site, species, climate, thinning, parameters, size_dist, settings),
       observations = .columns(observations, "observations"))
}

# The prior tables, one data frame or a list of them joined in order (as the command line's
# --priors A,B), as one data frame.
.priors <- function(priors) {
  if (is.data.frame(priors)) return(priors)
  if (!is.list(priors) || length(priors) == 0 || !all(vapply(priors, is.data.frame, TRUE))) {
    stop("priors: a data frame param_name, default, min, max[, mean, sd], or a list of them, is needed", call. = FALSE)
  }
  cols <- unique(unlist(lapply(priors, names)))
  filled <- lapply(priors, function(p) {
    for (c in setdiff(cols, names(p))) p[[c]] <- NA
    p[cols]
  })
  do.call(rbind, filled)
}

#' Calibrates parameters against observations: a point estimate or posterior draws.
calibrate_3PG <- function(site, species, climate, thinning = NULL, parameters = NULL, size_dist = NULL,
                          settings = list(), observations, priors,
                          method = c("lbfgs", "adam", "nuts", "dezs"), calibrate = NULL,
                          sigma = NULL, ignore_outside = FALSE, stands = NULL, label = "stand",
                          sigmas = c("shared", "per_stand"), estimate = c("map", "mle"),
                          starts = 1, start = c("centre", "defaults"), iterations = NULL,
                          learning_rate = 1e-3, gradient_tolerance = 1e-6, relative_tolerance = 0,
                          chains = NULL, tune = 1000, draws = 1000, burnin = NULL, seed = 0,
                          checkpoint = NULL, checkpoint_every = 1000, math = c("exact", "fast"),
                          allow_outside_defaults = FALSE, first_call = FALSE, correct = NULL) {
  method <- match.arg(method)
  sigmas <- match.arg(sigmas)
  estimate <- match.arg(estimate)
  start <- match.arg(start)
  math <- match.arg(math)
  if (missing(observations)) stop("observations: a data frame date, [species,] VARIABLE... is needed", call. = FALSE)
  if (missing(priors)) stop("priors: a data frame param_name, default, min, max[, mean, sd] is needed", call. = FALSE)
  if (!is.character(label) || length(label) != 1 || is.na(label) || label == "") {
    stop("label: one text is needed", call. = FALSE)
  }
  all_stands <- list(.stand(label, site, species, climate, thinning, parameters, size_dist, settings, observations))
  if (!is.null(stands)) {
    if (!is.list(stands) || is.null(names(stands)) || any(names(stands) == "")) {
      stop("stands: a named list of stands is needed, each a list of site, species, climate, ..., observations",
           call. = FALSE)
    }
    for (nm in names(stands)) {
      s <- stands[[nm]]
      if (!is.list(s) || is.data.frame(s)) stop(sprintf("stands: `%s` is not a list of tables", nm), call. = FALSE)
      unknown <- setdiff(names(s), c("site", "species", "climate", "thinning", "parameters", "size_dist",
                                      "settings", "observations"))
      if (length(unknown) > 0) {
        stop(sprintf("stands: `%s` has unknown parts: %s", nm, paste(unknown, collapse = ", ")), call. = FALSE)
      }
      all_stands[[length(all_stands) + 1]] <- do.call(.stand, c(list(label = nm), s))
    }
  }
  sigma <- .sigma(sigma)
  if (!is.null(checkpoint) && method != "dezs") {
    stop("checkpoint: only the DEzs sampler writes checkpoints (the long runs)", call. = FALSE)
  }
  if (!is.null(checkpoint)) checkpoint <- path.expand(as.character(checkpoint))
  options <- list(
    method = method, calibrate = if (is.null(calibrate)) NULL else as.character(calibrate),
    sigma_names = as.character(names(sigma)), sigma_values = as.double(sigma),
    ignore_outside = isTRUE(ignore_outside), sigmas = sigmas, estimate = estimate,
    starts = .number(starts, "starts"), start = start, iterations = .number(iterations, "iterations"),
    learning_rate = .number(learning_rate, "learning_rate"),
    gradient_tolerance = .number(gradient_tolerance, "gradient_tolerance"),
    relative_tolerance = .number(relative_tolerance, "relative_tolerance"),
    chains = .number(chains, "chains"), tune = .number(tune, "tune"), draws = .number(draws, "draws"),
    burnin = .number(burnin, "burnin"), seed = .number(seed, "seed"), checkpoint = checkpoint,
    checkpoint_every = .number(checkpoint_every, "checkpoint_every"), math = math,
    allow_outside_defaults = isTRUE(allow_outside_defaults), first_call = isTRUE(first_call),
    correct = .correct(correct)
  )
  out <- .rust(function() .Call(wrap__threepg_calibrate, all_stands, .columns(.priors(priors), "priors"), options))
  .warn(out$warnings)
  .note(out$notes)
  r <- out$result
  if (is.null(r)) return(invisible(NULL))
  r <- r[!vapply(r, is.null, TRUE)]
  frame <- function(x) as.data.frame(x, stringsAsFactors = FALSE, check.names = FALSE)
  for (part in intersect(c("estimate", "starts", "rmse", "draws", "summary"), names(r))) r[[part]] <- frame(r[[part]])
  sampled <- !is.null(r[["draws"]])
  if (sampled) names(r[["best"]]) <- r[["summary"]]$parameter
  if (length(r[["not_identified"]]) > 0) {
    message("note: not identified by the observations (zero likelihood gradient at the ",
            if (sampled) "centre and at the best draw" else "start and at the estimate", "): ",
            paste(r[["not_identified"]], collapse = ", "))
  }
  class(r) <- c(if (sampled) "threepg_posterior" else "threepg_estimate", "list")
  r
}

# (a print method, registered in NAMESPACE)
print.threepg_estimate <- function(x, ...) {
  cat(sprintf("threepg calibration (%s): log-likelihood %.6f at the best of %d start(s), %d iterations, stopped by %s\n",
              x$method, x$loglik, nrow(x$starts), x$iterations, x$stop))
  print(x$estimate[c("parameter", "estimate", "min", "max")], row.names = FALSE)
  invisible(x)
}

# (a print method, registered in NAMESPACE)
print.threepg_posterior <- function(x, ...) {
  cat(sprintf("threepg calibration (%s): %d chains x %d draws, %.0f evaluations\n", x$method,
              length(unique(x$draws$chain)), sum(x$draws$chain == 1), x$evaluations))
  print(x$summary, row.names = FALSE)
  invisible(x)
}
