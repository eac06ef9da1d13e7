//! The Python interpreter of the comparisons with Python packages (SALib, ArviZ): the one named
//! by `THREEPG_PYTHON`. Without it a comparison is skipped visibly (a `SKIPPED` line on standard
//! error, shown without `--nocapture`), and fails instead where `THREEPG_REQUIRE_PYTHON=1` (CI).

use std::io::Write;

/// The interpreter named by `THREEPG_PYTHON`, or `None` (with a `*** SKIPPED ... ***` line on
/// standard error) where it is not set; a panic instead where `THREEPG_REQUIRE_PYTHON=1`.
/// `what_for` says what the comparison needs, for the message: e.g. `"the comparison with
/// Python SALib (a Python with SALib >= 1.6: python3 -m venv /tmp/venv && /tmp/venv/bin/pip
/// install SALib)"`.
pub fn interpreter(what_for: &str) -> Option<String> {
    match std::env::var("THREEPG_PYTHON") {
        Ok(p) if !p.is_empty() => Some(p),
        _ => {
            let required = std::env::var("THREEPG_REQUIRE_PYTHON").is_ok_and(|v| v == "1");
            assert!(!required, "THREEPG_REQUIRE_PYTHON=1 but THREEPG_PYTHON is not set: {what_for} needs it");
            // straight to the standard error handle, which the test harness does not capture (it
            // captures `eprintln!`): the skip shows in a plain `cargo test`
            let line = format!(
                "\n*** SKIPPED: {what_for} needs THREEPG_PYTHON, the path of a Python interpreter (e.g. \
                 THREEPG_PYTHON=/tmp/venv/bin/python). Set THREEPG_REQUIRE_PYTHON=1 to make this a failure. ***\n\n"
            );
            let _ = std::io::stderr().write_all(line.as_bytes());
            None
        }
    }
}
