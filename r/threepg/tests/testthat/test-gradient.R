# Gradients: equal to the command line's, to finite differences, and usable by optim().

ex <- example_stand()
wrt <- c("alphaCx", "pFS20", "initial:biom_stem")

grad_ex <- function(...) {
  grad_3PG(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters, settings = ex$settings, ...)
}

test_that("grad_3PG returns the command line's tidy table", {
  g <- grad_ex(wrt = wrt, objective = "variable:biom_stem@last")
  expect_identical(names(g), c("input", "species", "value"))
  expect_identical(g$input, c("objective", "alphaCx", "pFS20", "initial:biom_stem"))
  expect_identical(g$species, c("", "Picea abies", "Picea abies", "Picea abies"))
  expect_identical(g$value[1], 262.81275969355494)
  r <- grad_ex(wrt = wrt, objective = "variable:biom_stem@last", mode = "forward")
  expect_equal(r$value, g$value, tolerance = 1e-10)
})

test_that("grad_3PG agrees with central differences", {
  g <- grad_ex(wrt = "alphaCx", objective = "variable:biom_stem@2015-06")
  p <- ex$parameters
  f <- function(x) {
    p[p$parameter == "alphaCx", 2] <- x
    df <- run_3PG(ex$site, ex$species, ex$climate, ex$thinning, p, settings = ex$settings)
    df$value[df$variable == "biom_stem" & df$date == as.Date("2015-06-30")]
  }
  x <- ex$parameters[ex$parameters$parameter == "alphaCx", 2]
  h <- 1e-6
  fd <- (f(x + h) - f(x - h)) / (2 * h)
  expect_equal(g$value[2], fd, tolerance = 1e-5)
})

test_that("grad_3PG equals `threepg gradient` of the command line", {
  cli <- need_cli()
  out <- tempfile(fileext = ".csv")
  status <- system2(cli, c("gradient", "--example", "--wrt", paste(wrt, collapse = ","),
                           "--objective", "variable:biom_stem@last", "--output", out))
  expect_identical(status, 0L)
  want <- read_3PG_table(out)
  g <- grad_ex(wrt = wrt, objective = "variable:biom_stem@last")
  expect_identical(g$input, want$input)
  expect_identical(g$species, want$species)
  expect_identical(g$value, want$value)
})

solling <- function(shared) {
  case <- file.path(shared, "reference", "solling_vignette_s1")
  inp <- case_inputs(case, read_3PG_table)
  inp$observations <- read_3PG_table(file.path(shared, "data", "solling", "observ_solling.csv"))
  inp$dir <- file.path(case, "inputs")
  inp
}

ll_solling <- function(s, wrt) {
  # param_solling's NA parameters give a warning (unused by these settings)
  suppressWarnings(loglik_3PG(s$site, s$species, s$climate, s$thinning, s$parameters, settings = s$settings,
             observations = s$observations, sigma = c(dbh = 1, height = 1.5), wrt = wrt))
}

test_that("the log-likelihood and its gradient equal the command line's", {
  shared <- need_shared()
  cli <- need_cli()
  s <- solling(shared)
  w <- c("alphaCx", "nWS", "sigma:dbh")
  expect_message(ll <- ll_solling(s, w), "left out of the likelihood: biom_stem")
  obs <- file.path(shared, "data", "solling", "observ_solling.csv")
  out <- tempfile(fileext = ".csv")
  status <- system2(cli, c("gradient", s$dir, "--wrt", paste(w, collapse = ","), "--observations", obs,
                           "--sigma", "dbh=1,height=1.5", "--output", out), stderr = FALSE)
  expect_identical(status, 0L)
  want <- read_3PG_table(out)
  expect_true(is.finite(want$value[1]))
  expect_identical(ll$loglik(ll$par), want$value[1])
  expect_identical(unname(ll$gradient(ll$par)), want$value[-1])
  expect_identical(names(ll$par), c("alphaCx:piab", "nWS:piab", "sigma:dbh"))
})

test_that("loglik_3PG works with optim(method = 'L-BFGS-B', gr = ...)", {
  shared <- need_shared()
  s <- solling(shared)
  ll <- suppressMessages(ll_solling(s, c("alphaCx", "sigma:dbh")))
  start <- ll$fn(ll$par)
  fit <- optim(ll$par, ll$fn, ll$gr, method = "L-BFGS-B", lower = c(0.01, 0.1), upper = c(0.1, 10),
               control = list(maxit = 5))
  expect_lt(fit$value, start)
  expect_identical(fit$value, ll$fn(fit$par))
  # the gradient is the derivative of fn
  h <- c(1e-6, 0)
  fd <- (ll$fn(fit$par + h) - ll$fn(fit$par - h)) / (2e-6)
  expect_equal(ll$gr(fit$par)[1], fd, tolerance = 1e-4)
})

test_that("bad gradient requests are R errors", {
  expect_error(grad_ex(wrt = "alphaCxx"), "wrt: ")
  expect_error(grad_ex(wrt = "alphaCx", objective = "variable:biomstem@last"), "objective: unknown output variable `biomstem`")
  expect_error(grad_ex(wrt = "alphaCx", objective = "variable:biom_stem@1990-01"), "not a simulated month")
})
