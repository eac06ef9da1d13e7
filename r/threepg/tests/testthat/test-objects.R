# The objects run_3PG returns have r3PG's classes, names, dimensions and column types.

ex <- example_stand()

test_that("the built-in stand comes as r3PG's input tables", {
  expect_named(ex, c("site", "species", "climate", "thinning", "parameters", "settings"), ignore.order = TRUE)
  expect_s3_class(ex$site, "data.frame")
  expect_identical(ex$site$from, "2000-01")
  expect_identical(ex$species$species, "Picea abies")
  expect_identical(nrow(ex$climate), 12L)
  expect_identical(nrow(ex$parameters), 82L)
})

run_ex <- function(...) {
  run_3PG(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters, settings = ex$settings, ...)
}

test_that("df_out = TRUE gives r3PG's long data frame", {
  df <- run_ex()
  expect_identical(class(df), "data.frame")
  expect_identical(names(df), c("date", "species", "group", "variable", "value"))
  expect_identical(vapply(df, function(x) class(x)[1], ""),
                   c(date = "Date", species = "character", group = "character", variable = "character", value = "numeric"))
  # 360 months (the first one the initial state), one species, 150 slots less the 8 Weibull
  # outputs (undefined without correct_bias)
  expect_identical(nrow(df), 360L * (150L - 8L))
  expect_identical(df$date[1], as.Date("2000-01-31"))
  expect_identical(max(df$date), as.Date("2029-12-31"))
  expect_identical(unique(df$group), c("climate", "stand", "canopy", "stocks", "modifiers", "production",
                                       "water_use", "mortality_management", "wood_delta", "weibull"))
  expect_false(anyNA(df$value))
  # the README's example figures
  at <- function(d, v) df$value[df$date == as.Date(d) & df$variable == v]
  expect_equal(at("2009-12-31", "stems_n"), 1461.0636129116713, tolerance = 1e-15)
  expect_equal(at("2029-12-31", "biom_stem"), 262.81275969355494, tolerance = 1e-15)
})

test_that("the long table's text columns behave as ordinary character vectors", {
  df <- run_ex()
  plain <- data.frame(lapply(df, function(x) if (is.character(x)) paste0(x, "") else x),
                      stringsAsFactors = FALSE)
  attr(plain, "row.names") <- attr(df, "row.names")
  expect_identical(df, plain)
  for (col in c("species", "group", "variable")) {
    x <- df[[col]]
    expect_identical(sort(unique(x)), sort(unique(plain[[col]])))
    expect_identical(x[c(1, length(x))], plain[[col]][c(1, length(x))])
    expect_identical(nchar(x), nchar(plain[[col]]))
  }
  expect_identical(df[df$variable == "lai", "value"], plain$value[plain$variable == "lai"])
  f <- tempfile(fileext = ".rds")
  saveRDS(df, f)
  expect_identical(readRDS(f), df)
  d2 <- df
  d2$variable[2] <- "changed"
  expect_identical(d2$variable[1:3], c(df$variable[1], "changed", df$variable[3]))
  expect_identical(df$variable[2], plain$variable[2])
  expect_identical(table(df$group)[["stand"]], sum(plain$group == "stand"))
})

test_that("df_out = FALSE gives r3PG's 4-D array [month, species, group, slot]", {
  a <- run_ex(df_out = FALSE)
  expect_true(is.array(a))
  expect_identical(typeof(a), "double")
  expect_identical(dim(a), c(360L, 1L, 10L, 15L))
  expect_null(dimnames(a))
  expect_identical(a[1, 1, 2, 1], 30)                     # age in month 1
  expect_identical(a[120, 1, 2, 2], 1461.0636129116713)  # stems_n, 2009-12
  expect_true(all(a[, , 1, 11:15] == 0))                 # unused climate slots
  # the long table is the array's cells that are not NA, in array order
  df <- run_ex()
  keep <- which(!is.na(a))
  expect_identical(df$value, a[keep])
  expect_identical(as.integer(row.names(df)), keep)
})

test_that("masked cohort-months are NA in every slot, as in r3PG", {
  shared <- need_shared()
  case <- file.path(shared, "reference", "mixture_cohort_enters_jun")
  inp <- case_inputs(case, read_3PG_table)
  a <- run_case(inp, df_out = FALSE)
  expect_identical(dim(a)[2], 2L)
  pinus <- which(inp$species$species == "Pinus sylvestris")
  expect_true(all(is.na(a[1:41, pinus, , ])))
  expect_false(any(is.nan(a[1:41, pinus, , ])))
  expect_false(anyNA(a[1:41, -pinus, 1:4, 1:10]))
  df <- run_case(inp)
  expect_identical(min(df$date[df$species == "Pinus sylvestris"]), as.Date("2004-06-30"))
})

test_that("settings may be NULL or partial; factors and Dates are accepted as text", {
  a <- run_ex(df_out = FALSE)
  b <- run_3PG(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters, settings = NULL, df_out = FALSE)
  expect_identical(a, b)
  site <- ex$site
  site$from <- as.Date("2000-01-01")
  sp <- ex$species
  sp$species <- factor(sp$species)
  c2 <- run_3PG(site, sp, ex$climate, ex$thinning, ex$parameters, df_out = FALSE)
  expect_identical(a, c2)
})
