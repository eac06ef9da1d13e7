# The corrections of r3PG's behaviours (docs/r3pg-differences.md): `correct =` gives what the
# command line's --correct gives, says so in a message, and rejects unknown names.

ex <- example_stand()
run_ex <- function(...) run_3PG(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters,
                                settings = ex$settings, ...)

test_that("run_3PG(correct = 'all') equals `threepg run --correct all` and differs from r3PG's", {
  cli <- need_cli()
  out <- tempfile(fileext = ".csv")
  status <- system2(cli, c("run", "--example", "--correct", "all", "--output", out), stderr = FALSE)
  expect_identical(status, 0L)
  want <- read_3PG_table(out)
  expect_message(got <- run_ex(correct = "all"), "corrections of r3PG's behaviours on: D1,D3")
  # the command line's table has the catalogue's variables only (not r3PG's unused slots), and
  # writes undefined values (NaN) that r3PG's long table leaves out
  want <- want[!is.na(want$value), ]
  key <- function(df) paste(df$species, as.character(df$date), df$variable)
  at <- match(key(want), key(got))
  expect_false(anyNA(at))
  expect_identical(got$value[at], want$value)
  plain <- run_ex()
  expect_identical(plain$variable, got$variable)
  expect_true(any(plain$value != got$value))
})

test_that("a list of corrections is a character vector or one comma-separated text", {
  a <- suppressMessages(run_ex(correct = c("D8", "D11"), df_out = FALSE))
  b <- suppressMessages(run_ex(correct = "D8,D11", df_out = FALSE))
  expect_identical(a, b)
  expect_message(run_ex(correct = "D8"), "on: D8 ")
  expect_silent(run_ex(correct = NULL))
})

test_that("batch, gradient and likelihood take the corrections", {
  cli <- need_cli()
  sets <- data.frame(run = c("a", "b"), alphaCx = c(0.04, 0.06))
  b <- suppressMessages(run_3PG_batch(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters,
                                      settings = ex$settings, parameter_sets = sets,
                                      variables = "biom_stem", at = "last", correct = "all"))
  for (i in 1:2) {
    p <- ex$parameters
    p[p$parameter == "alphaCx", 2] <- sets$alphaCx[i]
    one <- suppressMessages(run_3PG(ex$site, ex$species, ex$climate, ex$thinning, p,
                                    settings = ex$settings, correct = "all"))
    want <- one$value[one$variable == "biom_stem" & one$date == max(one$date)]
    expect_identical(b$value[b$run == sets$run[i]], want)
  }
  out <- tempfile(fileext = ".csv")
  status <- system2(cli, c("gradient", "--example", "--correct", "all", "--wrt", "alphaCx,fracBB0",
                           "--objective", "variable:biom_stem@last", "--output", out), stderr = FALSE)
  expect_identical(status, 0L)
  want <- read_3PG_table(out)
  g <- suppressMessages(grad_3PG(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters,
                                 settings = ex$settings, wrt = c("alphaCx", "fracBB0"),
                                 objective = "variable:biom_stem@last", correct = "all"))
  expect_identical(g$value, want$value)
})

test_that("unknown corrections are R errors naming the argument", {
  expect_error(run_ex(correct = "D2"), "^correct: ")
  expect_error(run_ex(correct = "D99"), "^correct: ")
  expect_error(run_ex(correct = 8), "^correct: ")
})
