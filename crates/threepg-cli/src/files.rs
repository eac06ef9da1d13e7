//! The files a command writes, as one transaction: every output path is checked and given a
//! temporary file before any work is done, the command writes into the temporaries, and only
//! when everything succeeded are they moved into place. A failure, Ctrl-C or SIGTERM leaves the
//! targets as they were and no temporary behind.
//!
//! - A regular file (or a missing one) is replaced atomically: a temporary with a unique name
//!   (two runs writing the same target never share one) in the target's folder, renamed over the
//!   target, keeping the permissions of a file it replaces.
//! - A symbolic link is followed: the file it points to is replaced, the link stays.
//! - A special file (`/dev/null`, a named pipe, a terminal, `/dev/stdout`) is written in place:
//!   the output goes to a temporary in the system's temporary folder first and is copied into
//!   the special file at the end.
//! - `-` is standard output.

use crate::Failure;
use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, Once};
use tempfile::{NamedTempFile, TempPath};

/// The temporaries of the running command, removed by the signal handler.
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Removes every registered temporary and exits with 130 (as a shell reports SIGINT) on Ctrl-C
/// or SIGTERM.
fn install_signal_handler() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // Without a handler the default action ends the process, which is still correct apart
        // from the temporaries; so a failure to install one is no reason to stop.
        let _ = ctrlc::set_handler(|| {
            if let Ok(list) = TEMPORARIES.lock() {
                for p in list.iter() {
                    let _ = fs::remove_file(p);
                }
            }
            std::process::exit(130);
        });
    });
}

fn register(path: &Path) {
    if let Ok(mut list) = TEMPORARIES.lock() {
        list.push(path.to_path_buf());
    }
}

fn unregister(path: &Path) {
    if let Ok(mut list) = TEMPORARIES.lock() {
        list.retain(|p| p != path);
    }
}

/// How an output reaches its target.
enum Kind {
    /// Rename the temporary over `target` (a regular or missing file; the resolved path of a
    /// link).
    Replace { target: PathBuf, mode: Option<fs::Permissions> },
    /// Copy the temporary into the special file `target` (opened for writing, not replaced).
    Copy { target: PathBuf },
}

/// One output file of a command.
struct Pending {
    /// The path the user gave, for messages.
    shown: PathBuf,
    temp: Option<TempPath>,
    kind: Kind,
}

impl Drop for Pending {
    fn drop(&mut self) {
        if let Some(t) = &self.temp {
            unregister(t);
        }
    }
}

/// The output files of one command (see the module documentation).
#[derive(Default)]
pub struct Outputs {
    files: Vec<Pending>,
}

/// Handle of one output of an [`Outputs`].
#[derive(Clone, Copy, Debug)]
pub struct Output(usize);

/// Whether `path` names standard output (`-`).
pub fn is_stdout(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// `writing PATH: MESSAGE` as a user error (exit code 2).
fn bad_path(path: &Path, message: impl std::fmt::Display) -> Failure {
    Failure::input(format!("writing {}: {message}", path.display()))
}

/// A sentence for an I/O error, without Rust's debug text.
pub fn describe(e: &io::Error) -> String {
    match e.kind() {
        io::ErrorKind::PermissionDenied => "permission denied".into(),
        io::ErrorKind::NotFound => "no such file or folder".into(),
        _ => {
            let s = e.to_string();
            // "No space left on device (os error 28)" -> "no space left on device"
            let s = s.split(" (os error").next().unwrap_or(&s).to_string();
            let mut c = s.chars();
            c.next().map(|f| f.to_lowercase().collect::<String>() + c.as_str()).unwrap_or(s)
        }
    }
}

impl Outputs {
    /// An empty set of outputs; installs the Ctrl-C / SIGTERM clean-up.
    pub fn new() -> Self {
        install_signal_handler();
        Self::default()
    }

    /// Prepares `path` for writing: fails (a user error, before any work) when its folder does
    /// not exist or cannot be written, or when it is a folder; creates its temporary.
    pub fn add(&mut self, path: &Path) -> Result<Output, Failure> {
        let meta = fs::symlink_metadata(path).ok();
        let resolved = match &meta {
            Some(m) if m.file_type().is_symlink() => fs::canonicalize(path).ok(),
            _ => None,
        };
        let (kind, folder) = match (&meta, &resolved) {
            // a link to an existing file: act on the file it points to
            (Some(m), Some(target)) if m.file_type().is_symlink() => match fs::metadata(target) {
                Ok(t) if t.is_file() => (
                    Kind::Replace { target: target.clone(), mode: Some(t.permissions()) },
                    folder_of(target).to_path_buf(),
                ),
                Ok(t) if t.is_dir() => return Err(bad_path(path, "it is a folder")),
                _ => (Kind::Copy { target: path.to_path_buf() }, std::env::temp_dir()),
            },
            // a dangling link: writing through it creates the file it points to
            (Some(m), None) if m.file_type().is_symlink() => {
                (Kind::Copy { target: path.to_path_buf() }, std::env::temp_dir())
            }
            (Some(m), _) if m.is_dir() => return Err(bad_path(path, "it is a folder")),
            (Some(m), _) if m.is_file() => (
                Kind::Replace { target: path.to_path_buf(), mode: Some(m.permissions()) },
                folder_of(path).to_path_buf(),
            ),
            (Some(_), _) => (Kind::Copy { target: path.to_path_buf() }, std::env::temp_dir()),
            (None, _) => {
                let folder = folder_of(path);
                if !folder.is_dir() {
                    return Err(bad_path(path, format!("the folder {} does not exist", folder.display())));
                }
                (Kind::Replace { target: path.to_path_buf(), mode: None }, folder.to_path_buf())
            }
        };
        if let Kind::Copy { target } = &kind {
            // a special file must be writable now, not only at the end
            fs::OpenOptions::new().write(true).open(target).map_err(|e| bad_path(path, describe(&e)))?;
        }
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("threepg-output");
        // keep the extension last: the plot writers choose the image format by it
        let suffix = path.extension().and_then(|e| e.to_str()).map(|e| format!(".{e}")).unwrap_or_default();
        let (prefix, suffix) = (format!(".{name}."), format!(".tmp{suffix}"));
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(&suffix);
        #[cfg(unix)]
        {
            // read and write for all, less the umask, as any new file (tempfile's default is 0600)
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(fs::Permissions::from_mode(0o666));
        }
        let temp = builder
            .tempfile_in(&folder)
            .map_err(|e| bad_path(path, format!("cannot create a file in {}: {}", folder.display(), describe(&e))))?;
        let temp = NamedTempFile::into_temp_path(temp);
        register(&temp);
        self.files.push(Pending { shown: path.to_path_buf(), temp: Some(temp), kind });
        Ok(Output(self.files.len() - 1))
    }

    /// Where the command writes output `o` (its temporary).
    pub fn path(&self, o: Output) -> &Path {
        self.files[o.0].temp.as_deref().expect("not committed yet")
    }

    /// The path the user gave for output `o`.
    pub fn shown(&self, o: Output) -> &Path {
        &self.files[o.0].shown
    }

    /// Runs `write` on a buffered writer into output `o`'s temporary (flushed and synced).
    pub fn write(&self, o: Output, write: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>) -> Result<(), Failure> {
        let fail = |e: io::Error| Failure::internal(format!("writing {}: {}", self.shown(o).display(), describe(&e)));
        let file = File::create(self.path(o)).map_err(fail)?;
        let mut w = BufWriter::new(file);
        write(&mut w).map_err(fail)?;
        w.into_inner().map_err(|e| fail(e.into_error()))?.sync_all().map_err(fail)
    }

    /// Moves every output into place (see the module documentation).
    pub fn commit(mut self) -> Result<(), Failure> {
        for mut p in self.files.drain(..) {
            let temp = p.temp.take().expect("committed once");
            let shown = p.shown.clone();
            let fail = |e: io::Error| Failure::internal(format!("writing {}: {}", shown.display(), describe(&e)));
            match &p.kind {
                Kind::Replace { target, mode } => {
                    if let Some(mode) = mode {
                        fs::set_permissions(&temp, mode.clone()).map_err(fail)?;
                    }
                    unregister(&temp);
                    temp.persist(target).map_err(|e| fail(e.error))?;
                }
                Kind::Copy { target } => {
                    let mut from = File::open(&temp).map_err(fail)?;
                    let mut to =
                        fs::OpenOptions::new().write(true).create(true).truncate(true).open(target).map_err(fail)?;
                    io::copy(&mut from, &mut to).map_err(pipe_or(fail))?;
                    to.flush().map_err(fail)?;
                    unregister(&temp);
                    drop(temp);
                }
            }
        }
        Ok(())
    }
}

/// The folder `path` will be written into (the working folder for a bare file name).
fn folder_of(path: &Path) -> &Path {
    path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."))
}

/// Maps a closed pipe to [`Failure::closed_pipe`] and anything else through `other`.
pub fn pipe_or(other: impl Fn(io::Error) -> Failure) -> impl Fn(io::Error) -> Failure {
    move |e| if e.kind() == io::ErrorKind::BrokenPipe { Failure::closed_pipe() } else { other(e) }
}

/// Runs `write` on buffered standard output; a closed pipe (`threepg variables | head -1`) is a
/// quiet stop.
pub fn write_stdout(write: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> Result<(), Failure> {
    let stdout = io::stdout();
    let mut w = BufWriter::new(stdout.lock());
    write(&mut w)
        .and_then(|_| w.flush())
        .map_err(pipe_or(|e| Failure::internal(format!("writing to standard output: {}", describe(&e)))))
}
