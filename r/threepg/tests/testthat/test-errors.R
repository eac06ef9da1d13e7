# The bad-input catalogue (threepg-io's tests/bad_input.rs) gives R errors naming the table,
# the row (as R numbers the rows of a data frame) and the column.

site <- data.frame(latitude = 47.5, altitude = 100, soil_class = 3, asw_i = 100, asw_min = 0,
                   asw_max = 160, from = "2001-01", to = "2001-04")
species <- data.frame(species = c("Fagus", "Pinus"), planted = "1958-01", fertility = 0.5,
                      stems_n = 800, biom_stem = 90, biom_root = c(10, 15), biom_foliage = c(1, 3))
climate <- data.frame(year = c(2000, rep(2001, 5)), month = c(12, 1:5),
                      tmp_min = c(-2, -1, 0, 3, 2, 7), tmp_max = c(3, 4, 7, 11, 12, 18),
                      prcp = c(80, 100, 30, 190, 140, 90), srad = c(4, 8, 12, 15, 17, 20),
                      frost_days = c(25, 20, 14, 10, 6, 0))
thinning <- data.frame(species = c("Fagus", "Pinus"), age = c(48, 50), stems_n = c(500, 400),
                       stem = 1, root = 1, foliage = 1)

run <- function(site. = site, species. = species, climate. = climate, thinning. = NULL,
                parameters = NULL, settings = list(), size_dist = NULL) {
  run_3PG(site., species., climate., thinning., parameters, size_dist, settings)
}

test_that("the valid stand runs", {
  df <- run()
  expect_identical(unique(df$species), c("Fagus", "Pinus"))
  expect_identical(max(df$date), as.Date("2001-04-30"))
})

set_cell <- function(df, col, row, value) {
  df[[col]][row] <- value
  df
}

test_that("bad site tables name the place", {
  s <- site
  names(s)[1] <- "latitud"
  expect_error(run(s), "site, column \"latitud\": unknown column \\(did you mean `latitude`\\?\\)", fixed = FALSE)
  expect_error(run(site[, names(site) != "asw_min"]), "site: missing column asw_min")
  expect_error(run(rbind(site, site)), "^site")
  expect_error(run(set_cell(site, "asw_i", 1, NA)), "site, row 1, column \"asw_i\": the cell is empty \\(NA\\)")
  expect_error(run(set_cell(site, "latitude", 1, "47.5N")), "site, row 1, column \"latitude\": `47.5N` is not a number")
  expect_error(run(set_cell(site, "latitude", 1, 80)), "site, row 1, column \"latitude\".*polar night")
  expect_error(run(set_cell(site, "from", 1, "01/2001")), "site, row 1, column \"from\".*YYYY-MM")
  expect_error(run(set_cell(site, "latitude", 1, 95)), "site, row 1, column \"latitude\".*\\[-90, 90\\]")
  expect_error(run(set_cell(site, "soil_class", 1, 2.5)), "site, row 1, column \"soil_class\"")
  expect_error(run(set_cell(site, "asw_i", 1, -1)), "site, row 1, column \"asw_i\".*>= 0")
  expect_error(run(set_cell(site, "asw_i", 1, Inf)), "site, row 1, column \"asw_i\".*not a finite number")
})

test_that("bad species, climate and thinning tables name the place", {
  expect_error(run(species. = set_cell(species, "fertility", 2, 1.5)), "species, row 2, column \"fertility\"")
  expect_error(run(species. = set_cell(species, "species", 2, "Fagus")), "species, row 2, column \"species\"")
  expect_error(run(species. = set_cell(species, "planted", 1, "1958/01")), "species, row 1, column \"planted\".*YYYY-MM")
  expect_error(run(species. = set_cell(species, "stems_n", 1, -5)), "species, row 1, column \"stems_n\"")
  expect_error(run(climate. = set_cell(climate, "tmp_min", 3, NA)), "climate, row 3, column \"tmp_min\"")
  expect_error(run(climate. = set_cell(climate, "prcp", 2, "lots")), "climate, row 2, column \"prcp\": `lots` is not a number")
  expect_error(run(climate. = climate[-3, ]), "^climate")
  expect_error(run(climate. = set_cell(climate, "tmp_max", 4, -10)), "climate, row 4, column \"tmp_")
  expect_error(run(thinning. = set_cell(thinning, "species", 2, "Picea")), "thinning, row 2, column \"species\": `Picea` is not in the species table")
  expect_error(run(thinning. = set_cell(thinning, "age", 1, NA)), "thinning, row 1, column \"age\"")
})

test_that("bad parameters and settings name the place", {
  p <- data.frame(parameter = c("alphaCx", "pFS2x"), Fagus = c(0.05, 1), Pinus = c(0.05, 1))
  expect_error(run(parameters = p), "parameters, row 2.*pFS2x")
  p2 <- data.frame(parameter = "alphaCx", Fagus = 0.05, Picea = 0.05)
  expect_error(run(parameters = p2), "parameters.*column \"Picea\"")
  expect_error(run(settings = list(light_model = 3)), "settings, row 1, column \"value\".*light_model = 3")
  expect_error(run(settings = list(light_modl = 2)), "settings, row 1, column \"value\".*unknown setting `light_modl`")
  expect_error(run(settings = list(light_model = 1, light_model = 2)), "given twice")
  expect_error(run(settings = list(correct_bias = 1)), "settings, column \"correct_bias\".*size_dist")
  expect_error(run(settings = list(2)), "settings: a named list is needed")
})

test_that("errors are R errors (conditions) without a Rust call in them, and nothing panics", {
  e <- tryCatch(run(set_cell(site, "asw_i", 1, NA)), error = function(e) e)
  expect_s3_class(e, "error")
  expect_null(e$call)
  expect_error(run(site. = list(1, 2)), "site")
  expect_error(run(site. = data.frame()), "site")
  expect_error(run(climate. = climate[0, ]), "climate")
})
