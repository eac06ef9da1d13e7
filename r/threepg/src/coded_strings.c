// Compact text columns for run_3PG's long table: an ALTREP character vector whose element i is
// levels[codes[i]], as R's own compact and deferred vectors are (R_ext/Altrep.h). The long table
// of a Solling run has 80,000 rows and three text columns of a few distinct values: storing
// codes makes building it cost no per-row string work. R reads an element through Elt; any
// code that asks for the data pointer gets an ordinary character vector, expanded once and kept.
#include <R.h>
#include <Rinternals.h>
#include <R_ext/Altrep.h>
#include <R_ext/Rdynload.h>

static R_altrep_class_t coded_strings_class;

// data1: list(codes, levels), codes an integer vector of 1-based indices into the character
// vector levels; data2: the expanded vector once made, else NULL.
static SEXP codes_of(SEXP x) { return VECTOR_ELT(R_altrep_data1(x), 0); }
static SEXP levels_of(SEXP x) { return VECTOR_ELT(R_altrep_data1(x), 1); }

static R_xlen_t coded_length(SEXP x) { return XLENGTH(codes_of(x)); }

static SEXP coded_elt(SEXP x, R_xlen_t i) {
    SEXP full = R_altrep_data2(x);
    if (full != R_NilValue) return STRING_ELT(full, i);
    return STRING_ELT(levels_of(x), INTEGER(codes_of(x))[i] - 1);
}

static SEXP coded_expand(SEXP x) {
    SEXP full = R_altrep_data2(x);
    if (full == R_NilValue) {
        R_xlen_t n = coded_length(x);
        const int *codes = INTEGER(codes_of(x));
        SEXP levels = levels_of(x);
        PROTECT(full = allocVector(STRSXP, n));
        for (R_xlen_t i = 0; i < n; i++) SET_STRING_ELT(full, i, STRING_ELT(levels, codes[i] - 1));
        R_set_altrep_data2(x, full);
        UNPROTECT(1);
    }
    return full;
}

static void *coded_dataptr(SEXP x, Rboolean writeable) {
    return (void *) STRING_PTR_RO(coded_expand(x));
}

static const void *coded_dataptr_or_null(SEXP x) {
    SEXP full = R_altrep_data2(x);
    return full == R_NilValue ? NULL : (const void *) STRING_PTR_RO(full);
}

static void coded_set_elt(SEXP x, R_xlen_t i, SEXP v) { SET_STRING_ELT(coded_expand(x), i, v); }

static int coded_no_na(SEXP x) { return R_altrep_data2(x) == R_NilValue; }

static Rboolean coded_inspect(SEXP x, int pre, int deep, int pvec, void (*inspect_subtree)(SEXP, int, int, int)) {
    Rprintf(" threepg coded strings (len=%lld, %s)\n", (long long) coded_length(x),
            R_altrep_data2(x) == R_NilValue ? "compact" : "expanded");
    return TRUE;
}

// Called from the Rust glue: a character vector of length(codes) whose element i is
// levels[codes[i]] (codes 1-based and within levels, as the glue makes them).
SEXP threepg_coded_strings(SEXP codes, SEXP levels) {
    SEXP data1 = PROTECT(allocVector(VECSXP, 2));
    SET_VECTOR_ELT(data1, 0, codes);
    SET_VECTOR_ELT(data1, 1, levels);
    SEXP x = R_new_altrep(coded_strings_class, data1, R_NilValue);
    UNPROTECT(1);
    return x;
}

void threepg_init_coded_strings(DllInfo *dll) {
    coded_strings_class = R_make_altstring_class("coded_strings", "threepg", dll);
    R_set_altrep_Length_method(coded_strings_class, coded_length);
    R_set_altrep_Inspect_method(coded_strings_class, coded_inspect);
    R_set_altvec_Dataptr_method(coded_strings_class, coded_dataptr);
    R_set_altvec_Dataptr_or_null_method(coded_strings_class, coded_dataptr_or_null);
    R_set_altstring_Elt_method(coded_strings_class, coded_elt);
    R_set_altstring_Set_elt_method(coded_strings_class, coded_set_elt);
    R_set_altstring_No_NA_method(coded_strings_class, coded_no_na);
}
