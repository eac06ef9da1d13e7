//! What the command-line tests share: running the binary and reading what it said.
#![allow(dead_code)] // each test file uses its own part

use std::path::Path;
use std::process::{Command, Output};

/// The `threepg` binary built for these tests.
pub const BIN: &str = env!("CARGO_BIN_EXE_threepg");

/// Runs `threepg` with `args`.
pub fn threepg(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

/// Standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Standard output as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A path as a command-line argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Asserts exit code 2 (bad input), every needle in the message, and no panic.
pub fn assert_input_error(o: &Output, needles: &[&str]) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "exit code {:?}: {e}", o.status.code());
    for n in needles {
        assert!(e.contains(n), "`{n}` not in: {e}");
    }
    assert!(!e.contains("panicked"), "{e}");
}
