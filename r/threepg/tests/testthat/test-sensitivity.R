# sensitivity_3PG gives what `threepg sensitivity` gives on the same stand, factors and seed.

ex <- example_stand()
factors <- data.frame(param_name = c("alphaCx", "pFS20", "cVPD"), default = c(0.05, 0.15, 5),
                      min = c(0.03, 0.1, 2), max = c(0.07, 0.3, 8))
sens_ex <- function(...) sensitivity_3PG(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters,
                                         settings = ex$settings, factors = factors, ...)

cli_table <- function(method, args) {
  cli <- need_cli()
  f <- tempfile(fileext = ".csv")
  write.csv(factors, f, row.names = FALSE)
  out <- tempfile(fileext = ".csv")
  status <- system2(cli, c("sensitivity", method, "--example", "--factors", f, args, "--output", out),
                    stderr = FALSE)
  expect_identical(status, 0L)
  read_3PG_table(out)
}

test_that("Morris equals the command line's, and the flat factor is named with its reason", {
  want <- cli_table("morris", c("--objective", "biom_stem@last", "--trajectories", "12", "--levels", "6",
                                "--seed", "3"))
  expect_message(got <- sens_ex(method = "morris", objective = "biom_stem@last", trajectories = 12,
                                levels = 6, seed = 3),
                 "cVPD: not read by the model under the chosen settings")
  expect_identical(names(got), c("objective", "factor", "mu", "mu_star", "sigma", "mu_star_conf"))
  expect_identical(got$factor, want$factor)
  expect_identical(got$objective, rep("biom_stem@last", 3))
  for (col in c("mu", "mu_star", "sigma", "mu_star_conf")) expect_identical(got[[col]], want[[col]])
  expect_true(got$mu_star[1] > 1)
  expect_identical(got$mu_star[3], 0)
})

test_that("Sobol and DGSM equal the command line's, for several objectives", {
  objs <- c("biom_stem@last", "mean:lai@2001-01..2010-12")
  want <- cli_table("sobol", c("--objective", objs[1], "--objective", objs[2], "--n", "64", "--resamples", "50"))
  got <- suppressMessages(sens_ex(method = "sobol", objective = objs, n = 64, resamples = 50))
  expect_identical(got$objective, want$objective)
  for (col in c("S1", "S1_conf", "ST", "ST_conf")) expect_identical(got[[col]], want[[col]])
  want <- cli_table("dgsm", c("--objective", objs[1], "--n", "16", "--resamples", "50"))
  got <- suppressMessages(sens_ex(method = "dgsm", objective = objs[1], n = 16, resamples = 50))
  for (col in c("nu", "nu_scaled", "ST_upper")) expect_identical(got[[col]], want[[col]])
  expect_true(all(got$nu[1:2] > 0))
})

test_that("the log-likelihood of observations is an objective, with the sigmas given", {
  obs <- data.frame(date = c("2005-12", "2010-12"), biom_stem = c(60, 90))
  got <- suppressMessages(sens_ex(method = "morris", objective = "loglik", observations = obs,
                                  sigma = c(biom_stem = 5), trajectories = 6, levels = 4))
  expect_identical(got$objective, rep("loglik", 3))
  expect_true(all(is.finite(got$mu_star)))
  expect_error(sens_ex(method = "morris", objective = "loglik", trajectories = 6),
               "objective `loglik`: a log-likelihood needs observations")
})

test_that("bad input is an R error naming the argument", {
  expect_error(sens_ex(objective = "biom_stam@last", trajectories = 4), "objective `biom_stam@last`: unknown output variable")
  bad <- factors
  bad$param_name[2] <- "pFS2O"
  expect_error(sensitivity_3PG(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters,
                               settings = ex$settings, factors = bad, objective = "biom_stem@last"),
               "pFS2O")
  expect_error(sens_ex(objective = "biom_stem@last", conf_level = 2), "conf_level: 2 is not between 0 and 1")
  expect_error(sens_ex(objective = "biom_stem@last", trajectories = -1), "trajectories")
})
