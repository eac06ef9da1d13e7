//! `threepg example DIR`: writes the built-in example as r3PG input tables that a user can edit
//! and run again with `threepg run DIR`.

use crate::files::{describe, Outputs};
use crate::Failure;
use std::io::Write as _;
use std::path::Path;

/// The example's tables as (file name, CSV text) ([`threepg_io::example_tables`]).
pub fn tables() -> Vec<(&'static str, String)> {
    threepg_io::example_tables()
}

/// Writes the example tables into `dir` (created if needed); refuses to overwrite files. The
/// tables are written together or not at all.
pub fn write(dir: &Path) -> Result<(), Failure> {
    std::fs::create_dir_all(dir)
        .map_err(|e| Failure::input(format!("creating {}: {}", dir.display(), describe(&e))))?;
    let tables = tables();
    for (name, _) in &tables {
        let path = dir.join(name);
        if path.exists() {
            return Err(Failure::input(format!("{} exists already; choose an empty folder", path.display())));
        }
    }
    let mut outs = Outputs::new();
    for (name, text) in &tables {
        let o = outs.add(&dir.join(name))?;
        outs.write(o, |w| w.write_all(text.as_bytes()))?;
    }
    outs.commit()
}
