# Every reference case of r3PG 0.1.7 through run_3PG, both output forms.

cases <- function(shared) {
  d <- list.dirs(file.path(shared, "reference"), recursive = FALSE)
  d[file.exists(file.path(d, "case.json"))]
}

test_that("there are 22 reference cases", {
  shared <- need_shared()
  expect_length(cases(shared), 22)
})

test_that("every case read with the package's reader equals r3PG's array bit for bit", {
  shared <- need_shared()
  for (case in cases(shared)) {
    inp <- case_inputs(case, read_3PG_table)
    a <- run_case(inp, df_out = FALSE)
    e <- expected_array(case, inp$species$species)
    expect_identical(dim(a), dim(e$array), label = basename(case))
    a[e$skip] <- 0
    e$array[e$skip] <- 0
    expect_true(same_bits(a, e$array), label = basename(case))
    # the unused slots hold 0 (or NA where the cohort is masked)
    cat <- i_output(shared)
    unused <- grepl("^var_", cat$variable_name) | cat$variable_name == "volume_extracted"
    for (k in which(unused)) {
      sl <- a[, , cat$group_id[k], cat$variable_id[k]]
      expect_true(all(sl[!is.na(sl)] == 0), label = paste(basename(case), cat$variable_name[k]))
    }
  }
})

test_that("every case read with read.csv equals r3PG's array within 1e-12", {
  shared <- need_shared()
  for (case in cases(shared)) {
    inp <- case_inputs(case, r_csv)
    a <- run_case(inp, df_out = FALSE)
    e <- expected_array(case, inp$species$species)
    a[e$skip] <- 0
    e$array[e$skip] <- 0
    expect_true(close_to(a, e$array, 1e-12), label = basename(case))
  }
})

test_that("first calls (correct_bias = 1) equal r3PG's first call in a session", {
  shared <- need_shared()
  firsts <- Filter(function(c) file.exists(file.path(c, "output_first_call.csv")), cases(shared))
  expect_gt(length(firsts), 0)
  for (case in firsts) {
    inp <- case_inputs(case, read_3PG_table)
    e <- expected_array(case, inp$species$species, "output_first_call.csv")
    a <- run_case(inp, df_out = FALSE, first_call = TRUE)
    a[e$skip] <- 0
    e$array[e$skip] <- 0
    expect_true(same_bits(a, e$array), label = basename(case))
    # and the steady state differs from it
    b <- run_case(inp, df_out = FALSE)
    b[e$skip] <- 0
    expect_false(same_bits(b, e$array), label = basename(case))
  }
})

# r3PG's long table built independently from the reference output: every cell that is not NA
# (r3PG drops NA and NaN), the unused slots as 0 in unmasked months, ordered as r3PG's
# as.data.frame.table orders them (month, species, group, slot).
expected_long <- function(case, species, shared) {
  out <- read_3PG_table(file.path(case, "output.csv"))
  cat <- i_output(shared)
  n_m <- max(out$month_index)
  alive <- unique(out[out$group_id == 2 & out$variable_id == 2 & !is.na(out$value), c("month_index", "species", "date")])
  unused <- cat[grepl("^var_", cat$variable_name) | cat$variable_name == "volume_extracted", ]
  zeros <- do.call(rbind, lapply(seq_len(nrow(unused)), function(k) {
    data.frame(month_index = alive$month_index, date = alive$date, species = alive$species,
               group_id = unused$group_id[k], variable_id = unused$variable_id[k],
               variable = unused$variable_name[k], value = 0, stringsAsFactors = FALSE)
  }))
  all <- rbind(out[!is.na(out$value), names(zeros)], zeros)
  s <- match(all$species, species)
  all <- all[order(all$variable_id, all$group_id, s, all$month_index), ]
  groups <- unique(cat$variable_group)
  first <- as.Date(paste0(all$date, "-01"))
  month_end <- as.Date(vapply(first, function(d) as.character(seq(d, by = "month", length.out = 2)[2] - 1), ""))
  list(
    date = month_end, species = all$species, group = groups[all$group_id], variable = all$variable,
    value = all$value,
    position = all$month_index + n_m * (s - 1 + length(species) * (all$group_id - 1 + 10 * (all$variable_id - 1)))
  )
}

test_that("every case as r3PG's long data frame (df_out = TRUE) equals the reference", {
  shared <- need_shared()
  for (case in cases(shared)) {
    inp <- case_inputs(case, read_3PG_table)
    df <- run_case(inp)
    e <- expected_long(case, inp$species$species, shared)
    # the undefined slots (left out of the reference) are NaN here and so left out too
    expect_identical(nrow(df), length(e$value), label = basename(case))
    expect_identical(df$date, e$date, label = basename(case))
    expect_identical(df$species, e$species, label = basename(case))
    expect_identical(df$group, e$group, label = basename(case))
    expect_identical(df$variable, e$variable, label = basename(case))
    expect_identical(df$value, e$value, label = basename(case))
    expect_identical(as.integer(row.names(df)), as.integer(e$position), label = basename(case))
  }
})
