# run_3PG_batch equals a loop of run_3PG.

ex <- example_stand()

with_parameters <- function(values) {
  p <- ex$parameters
  for (n in names(values)) p[p$parameter == n, 2] <- values[[n]]
  p
}

test_that("run_3PG_batch equals run_3PG run by run, bit for bit", {
  sets <- data.frame(run = c("a", "b", "c"), alphaCx = c(0.04, 0.05, NA), pFS20 = c(0.2, NA, 0.3))
  vars <- c("biom_stem", "dbh", "stems_n")
  at <- c("last", "2010-06", "first")
  b <- run_3PG_batch(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters, settings = ex$settings,
                     parameter_sets = sets, variables = vars, at = at)
  expect_identical(names(b), c("run", "species", "variable", "date", "value"))
  expect_identical(class(b$date), "Date")
  expect_identical(nrow(b), 3L * 3L * 3L)
  for (i in seq_len(nrow(sets))) {
    vals <- as.list(sets[i, c("alphaCx", "pFS20")])
    vals <- vals[!is.na(unlist(vals))]
    df <- run_3PG(ex$site, ex$species, ex$climate, ex$thinning, with_parameters(vals), settings = ex$settings)
    mine <- b[b$run == sets$run[i], ]
    for (k in seq_len(nrow(mine))) {
      want <- df$value[df$variable == mine$variable[k] & df$date == mine$date[k]]
      expect_identical(mine$value[k], want, label = paste(sets$run[i], mine$variable[k], mine$date[k]))
    }
  }
  expect_identical(sort(unique(b$date)), as.Date(c("2000-01-31", "2010-06-30", "2029-12-31")))
})

test_that("bad parameter sets are R errors naming the place", {
  run <- function(sets, ...) {
    run_3PG_batch(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters,
                  parameter_sets = sets, variables = "biom_stem", ...)
  }
  expect_error(run(data.frame(alphaCxx = 0.05)), "unknown parameter `alphaCxx`.*alphaCx")
  expect_error(run(data.frame(run = c(1, 1), alphaCx = c(0.05, 0.06))), "row 3, column `run`: run `1` is given twice")
  expect_error(run(data.frame(alphaCx = c(0.05, Inf))), "row 3, column `alphaCx`.*not a finite number")
  expect_error(run(data.frame(alphaCx = 0.05), at = "1990-01"), "at: 1990-01 is not a simulated month")
  expect_error(run_3PG_batch(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters,
                             parameter_sets = data.frame(alphaCx = 0.05), variables = "biomstem"),
               "variables: unknown output variable `biomstem`")
})

test_that("run_3PG_batch on the generated kernel is the CPU engine's, and a missing GPU says so", {
  sets <- data.frame(alphaCx = c(0.04, 0.05, 0.06), pFS20 = c(0.2, 0.25, 0.3))
  run <- function(...) {
    run_3PG_batch(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters, settings = ex$settings,
                  parameter_sets = sets, variables = c("biom_stem", "lai"), at = c("2005-03", "last"), ...)
  }
  cpu <- run()
  expect_identical(run(device = "cpu-kernel"), cpu)
  single <- run(device = "cpu-kernel", precision = "single")
  expect_equal(single$value, cpu$value, tolerance = 1e-4)
  expect_false(identical(single$value, cpu$value))
  expect_error(run(device = "gpu"), "device: `gpu` is not cpu, cuda or cpu-kernel")
  # float32 lanes on the CPU engine: within 1e-4 of double, not double's values
  lanes <- run(precision = "single")
  expect_equal(lanes$value, cpu$value, tolerance = 1e-4)
  expect_false(identical(lanes$value, cpu$value))
  expect_error(run(precision = "half"), "precision: `half` is not double or single")
  # without a GPU an error that says what is missing; with one, the CPU's values to 1e-9
  gpu <- tryCatch(run(device = "cuda"), error = function(e) e)
  if (inherits(gpu, "error")) {
    expect_match(conditionMessage(gpu), "no CUDA GPU: ")
  } else {
    expect_equal(gpu$value, cpu$value, tolerance = 1e-9)
  }
})
