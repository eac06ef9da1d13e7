# calibrate_3PG gives what `threepg calibrate` gives on the same stands, priors and seed.

ex <- example_stand()
obs <- data.frame(date = c("2005-12", "2010-12", "2015-12", "2020-12"), biom_stem = c(150, 135, 190, 180))
priors <- data.frame(param_name = c("alphaCx", "cVPD", "err_biom_stem"), default = c(0.05, 5, 5),
                     min = c(0.03, 2, 1), max = c(0.07, 8, 20))
cal_ex <- function(..., pr = priors) calibrate_3PG(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters,
                                                   settings = ex$settings, observations = obs, priors = pr, ...)

# `threepg calibrate` on the example (or the stands in `input`) with these priors and
# observations; the output folder.
cli_calibrate <- function(args, input = "--example", observations = obs) {
  cli <- need_cli()
  p <- tempfile(fileext = ".csv")
  write.csv(priors, p, row.names = FALSE)
  o <- tempfile(fileext = ".csv")
  write.csv(observations, o, row.names = FALSE)
  dir <- tempfile()
  status <- system2(cli, c("calibrate", input, "--observations", o, "--priors", p, args, "--output-dir", dir),
                    stdout = FALSE, stderr = FALSE)
  expect_identical(status, 0L)
  dir
}

test_that("L-BFGS from several starts equals the command line's estimate, bit for bit", {
  dir <- cli_calibrate(c("--method", "lbfgs", "--starts", "3", "--seed", "2"))
  expect_message(got <- cal_ex(method = "lbfgs", starts = 3, seed = 2),
                 "not identified by the observations .*: cVPD")
  expect_s3_class(got, "threepg_estimate")
  want <- read_3PG_table(file.path(dir, "estimate.csv"))
  expect_identical(got$estimate$parameter, want$parameter)
  for (col in c("estimate", "start", "min", "max", "loglik_gradient")) expect_identical(got$estimate[[col]], want[[col]])
  starts <- read_3PG_table(file.path(dir, "starts.csv"))
  expect_identical(got$starts$start, as.integer(starts$start + 1))
  for (col in c("objective", "loglik", "alphaCx", "cVPD", "err_biom_stem")) expect_identical(got$starts[[col]], starts[[col]])
  expect_identical(got$starts$stop, starts$stop)
  expect_identical(got$loglik, max(starts$loglik[starts$objective == max(starts$objective)]))
  expect_identical(got$estimate$loglik_gradient[2], 0)
  expect_identical(got$rmse$variable, "biom_stem")
  expect_true(got$rmse$estimate < got$rmse$start)
  expect_identical(got$rmse$n, 4L)
})

test_that("Adam and maximum likelihood equal the command line's", {
  dir <- cli_calibrate(c("--method", "adam", "--estimate", "mle", "--iterations", "300", "--learning-rate", "0.02"))
  got <- suppressMessages(cal_ex(method = "adam", estimate = "mle", iterations = 300, learning_rate = 0.02))
  want <- read_3PG_table(file.path(dir, "estimate.csv"))
  expect_identical(got$estimate$estimate, want$estimate)
  expect_identical(got$iterations, 300L)
})

test_that("DEzs and NUTS draw what the command line draws, and resume from a checkpoint", {
  dir <- cli_calibrate(c("--method", "dezs", "--iterations", "200", "--seed", "4"))
  got <- suppressWarnings(suppressMessages(cal_ex(method = "dezs", iterations = 200, seed = 4)))
  expect_s3_class(got, "threepg_posterior")
  want <- read_3PG_table(file.path(dir, "draws.csv"))
  expect_identical(names(got$draws), c("chain", "draw", "alphaCx", "cVPD", "err_biom_stem", "lp", "acceptance_rate"))
  expect_identical(got$draws$chain, as.integer(want$chain + 1))
  for (col in names(want)[-(1:2)]) expect_identical(got$draws[[col]], want[[col]])
  # chains started at the Laplace approximation: as on the command line
  dir_l <- cli_calibrate(c("--method", "dezs", "--iterations", "60", "--seed", "4", "--init", "laplace"))
  lap <- suppressWarnings(suppressMessages(cal_ex(method = "dezs", iterations = 60, seed = 4, init = "laplace")))
  want_l <- read_3PG_table(file.path(dir_l, "draws.csv"))
  for (col in c("alphaCx", "cVPD", "err_biom_stem", "lp")) expect_identical(lap$draws[[col]], want_l[[col]])
  expect_error(cal_ex(method = "dezs", init = "mode"), "should be one of")
  # thin = 4: generations 104, 108, ..., 200 of the same chains (burn-in 100)
  thinned <- suppressWarnings(suppressMessages(cal_ex(method = "dezs", iterations = 200, seed = 4, thin = 4)))
  expect_identical(nrow(thinned$draws), 3L * 25L)
  every <- got$draws$draw %% 4 == 0
  expect_identical(thinned$draws$alphaCx, got$draws$alphaCx[every])
  summary <- read_3PG_table(file.path(dir, "summary.csv"))
  expect_identical(got$summary$parameter, summary[[1]])
  for (col in names(summary)[-1]) expect_identical(got$summary[[col]], summary[[col]])
  expect_true(got$acceptance_rate > 0 && got$acceptance_rate < 1)
  expect_identical(unname(got$best), unlist(got$draws[which.max(got$draws$lp), 3:5], use.names = FALSE))
  # a checkpointed run stopped at 120 generations and resumed to 200 draws the same
  ck <- tempfile(fileext = ".json")
  part <- suppressWarnings(suppressMessages(cal_ex(method = "dezs", iterations = 120, burnin = 100, seed = 4,
                                                   checkpoint = ck)))
  expect_true(file.exists(ck))
  expect_message(rest <- suppressWarnings(cal_ex(method = "dezs", iterations = 200, burnin = 100, seed = 4,
                                                 checkpoint = ck)), "resuming .* at generation 120")
  expect_identical(rest$draws, got$draws)
  expect_identical(nrow(part$draws), 3L * 20L)

  dir <- cli_calibrate(c("--method", "nuts", "--chains", "2", "--tune", "40", "--draws", "30", "--seed", "1"))
  got <- suppressWarnings(suppressMessages(cal_ex(method = "nuts", chains = 2, tune = 40, draws = 30, seed = 1)))
  want <- read_3PG_table(file.path(dir, "draws.csv"))
  for (col in c("alphaCx", "cVPD", "err_biom_stem", "lp")) expect_identical(got$draws[[col]], want[[col]])
  expect_length(got$divergences, 2)
  # the low-rank mass matrix: the command line's draws too, and other draws than the diagonal's
  dir <- cli_calibrate(c("--method", "nuts", "--chains", "2", "--tune", "40", "--draws", "30", "--seed", "1",
                         "--mass-matrix", "low-rank"))
  low <- suppressWarnings(suppressMessages(cal_ex(method = "nuts", chains = 2, tune = 40, draws = 30, seed = 1,
                                                  mass_matrix = "low-rank")))
  want <- read_3PG_table(file.path(dir, "draws.csv"))
  for (col in c("alphaCx", "cVPD", "err_biom_stem", "lp")) expect_identical(low$draws[[col]], want[[col]])
  expect_false(identical(low$draws$alphaCx, got$draws$alphaCx))
  expect_error(cal_ex(method = "nuts", mass_matrix = "dense"), "should be one of")
})

test_that("several stands share the parameters, with their own sigmas, as on the command line", {
  cli <- need_cli()
  root <- tempfile()
  a <- file.path(root, "A")
  b <- file.path(root, "B")
  expect_identical(system2(cli, c("example", a), stdout = FALSE), 0L)
  expect_identical(system2(cli, c("example", b), stdout = FALSE), 0L)
  site_b <- readLines(file.path(b, "site.csv"))
  site_b[2] <- sub("^51.76,508,", "48.2,700,", site_b[2])
  writeLines(site_b, file.path(b, "site.csv"))
  obs_b <- data.frame(date = c("2010-12", "2020-12"), biom_stem = c(120, 170))
  ob <- tempfile(fileext = ".csv")
  write.csv(obs_b, ob, row.names = FALSE)
  dir <- cli_calibrate(c("--stand", paste0(b, "=", ob), "--sigmas", "per-stand", "--method", "lbfgs"), input = a)
  stand <- function(d) {
    t <- function(f) read_3PG_table(file.path(d, f))
    s <- t("settings.csv")
    list(site = t("site.csv"), species = t("species.csv"), climate = t("climate.csv"),
         thinning = t("thinning.csv"), parameters = t("parameters.csv"),
         settings = stats::setNames(as.list(s$value), s$setting))
  }
  sa <- stand(a)
  got <- suppressMessages(calibrate_3PG(sa$site, sa$species, sa$climate, sa$thinning, sa$parameters,
                                        settings = sa$settings, observations = obs, priors = priors,
                                        label = "A", stands = list(B = c(stand(b), list(observations = obs_b))),
                                        sigmas = "per_stand"))
  want <- read_3PG_table(file.path(dir, "estimate.csv"))
  expect_identical(got$estimate$parameter, c("alphaCx", "cVPD", "err_biom_stem@A", "err_biom_stem@B"))
  expect_identical(got$estimate$parameter, want$parameter)
  expect_identical(got$estimate$estimate, want$estimate)
  expect_identical(got$rmse$variable, c("A: biom_stem", "B: biom_stem"))
  expect_error(calibrate_3PG(sa$site, sa$species, sa$climate, observations = obs, priors = priors, label = "B",
                             stands = list(B = c(stand(b), list(observations = obs_b)))),
               "stands: two stands are labelled `B`")
})

test_that("bad calibrations are R errors naming the argument", {
  zero <- priors
  zero$min[3] <- 0
  expect_error(cal_ex(pr = zero), "priors, row 4, column \"min\": the error sigma `err_biom_stem` has range \\[0, 20\\]")
  fixed <- data.frame(param_name = "alphaCx", default = 0.05, min = NA, max = NA)
  expect_error(cal_ex(pr = fixed), "priors: no row has a range")
  late <- rbind(obs, data.frame(date = "2031-12", biom_stem = 200))
  expect_error(calibrate_3PG(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters, settings = ex$settings,
                             observations = late, priors = priors),
               "observations: the observation of biom_stem at 2031-12 lies outside .*ignore_outside = TRUE")
  expect_message(calibrate_3PG(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters,
                               settings = ex$settings, observations = late, priors = priors,
                               ignore_outside = TRUE, iterations = 2),
                 "1 observations outside 2000-01 to 2029-12 left out")
  expect_error(cal_ex(method = "nuts", checkpoint = tempfile()), "checkpoint: only the DEzs sampler")
  expect_error(cal_ex(calibrate = "alphaCy"), "calibrate: ")
  expect_error(cal_ex(start = "defaults", pr = transform(priors, default = c(0.07, 5, 5))),
               "start = \"defaults\": the default of `alphaCx` \\(0.07\\) is not inside its range")
  expect_error(cal_ex(method = "dezs", iterations = 10, burnin = 10), "burnin: a burn-in of 10 leaves none")
  expect_error(cal_ex(sigma = 3), "sigma: a named vector is needed")
  outside <- transform(priors, default = c(0.09, 5, 5))
  expect_error(cal_ex(pr = outside),
               "the calibration methods start from the centre or from prior draws and never use such a default: allow_outside_defaults = TRUE accepts the table")
  expect_warning(suppressMessages(cal_ex(pr = outside, allow_outside_defaults = TRUE, iterations = 2)),
                 "priors, row 2: the default of `alphaCx` \\(0.09\\) lies outside its range \\[0.03, 0.07\\]; it is not used")
})
