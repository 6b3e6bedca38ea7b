//! Files in and out, safely.
//!
//! Inputs are read only from regular files ([`open_input`], [`read_input`]): a FIFO would
//! block and `/dev/zero` never ends, so both are refused at once, and a file is read whole only
//! within the budget's [`crate::limits::Limits::max_file_bytes`].
//!
//! Outputs are written under a temporary name beside the target and renamed over it
//! ([`PendingFile`]), so no half-written file is ever left under its final name. Only a regular
//! file (or a symlink to one, which stays a symlink) is replaced, keeping its mode; a directory,
//! device node, FIFO or socket is refused. Every temporary file is registered while it exists,
//! so a signal handler can remove them all before the process exits ([`remove_pending_files`]).

use std::fs::{File, Permissions};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::limits;

/// What a file system object is, for messages.
fn kind_of(file_type: std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if file_type.is_dir() {
        "a directory"
    } else if file_type.is_fifo() {
        "a FIFO"
    } else if file_type.is_char_device() {
        "a character device"
    } else if file_type.is_block_device() {
        "a block device"
    } else if file_type.is_socket() {
        "a socket"
    } else if file_type.is_symlink() {
        "a symbolic link"
    } else {
        "not a regular file"
    }
}

fn not_regular(file_type: std::fs::FileType, role: &str) -> std::io::Error {
    std::io::Error::new(
        std::io::ErrorKind::InvalidInput,
        format!("it is {}, not a regular file ({role})", kind_of(file_type)),
    )
}

/// Opens an input file, refusing anything but a regular file (symlinks are followed).
pub fn open_input(path: &Path) -> std::io::Result<File> {
    // Look before opening: opening a FIFO for reading blocks until a writer comes.
    let before = std::fs::metadata(path)?;
    if !before.is_file() {
        return Err(not_regular(before.file_type(), "only files are read"));
    }
    let file = File::open(path)?;
    // And after, in case it was swapped in between.
    let after = file.metadata()?;
    if !after.is_file() {
        return Err(not_regular(after.file_type(), "only files are read"));
    }
    Ok(file)
}

/// Reads a whole input file, refusing one larger than the budget's file limit.
pub fn read_input(path: &Path) -> std::io::Result<Vec<u8>> {
    read_input_up_to(path, u64::MAX)
}

/// Reads a whole input file of at most `max_bytes` (and the budget's file limit): formats whose
/// parsed form is many times their text (TOML, JSON) take a smaller cap than the budget's.
pub fn read_input_up_to(path: &Path, max_bytes: u64) -> std::io::Result<Vec<u8>> {
    let (mut file, len) = open_input_within(path, max_bytes)?;
    let mut bytes = Vec::with_capacity(usize::try_from(len).unwrap_or(0));
    file.read_to_end(&mut bytes)?;
    let mut budget = limits::current();
    budget.max_file_bytes = budget.max_file_bytes.min(max_bytes);
    budget
        .file_bytes(bytes.len() as u64)
        .map_err(limits::LimitExceeded::into_io)?;
    Ok(bytes)
}

/// An input file of at most `max_bytes` (and the budget's file limit), for reading as a
/// stream, and its size. It reads one byte past the limit, so that a file grown while it is
/// read (or one claiming a size of 0, as /proc's do) shows as too long to its reader.
pub fn open_input_within(
    path: &Path,
    max_bytes: u64,
) -> std::io::Result<(std::io::Take<File>, u64)> {
    let file = open_input(path)?;
    let mut budget = limits::current();
    budget.max_file_bytes = budget.max_file_bytes.min(max_bytes);
    let len = file.metadata()?.len();
    budget
        .file_bytes(len)
        .map_err(limits::LimitExceeded::into_io)?;
    Ok((file.take(budget.max_file_bytes.saturating_add(1)), len))
}

/// Reads a whole input file as UTF-8 text.
pub fn read_input_text(path: &Path) -> std::io::Result<String> {
    read_input_text_up_to(path, u64::MAX)
}

/// Reads a whole input file of at most `max_bytes` as UTF-8 text.
pub fn read_input_text_up_to(path: &Path, max_bytes: u64) -> std::io::Result<String> {
    String::from_utf8(read_input_up_to(path, max_bytes)?).map_err(|e| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "not UTF-8 text (an invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

/// Where an output at `path` really goes, and the mode to keep: the path itself when nothing
/// is there, the file when it is a regular file or a symlink to one. Anything else is refused.
pub fn output_target(path: &Path) -> std::io::Result<(PathBuf, Option<Permissions>)> {
    let link = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Ok((path.to_path_buf(), None));
        }
        Err(e) => return Err(e),
    };
    if link.is_file() {
        return Ok((path.to_path_buf(), Some(link.permissions())));
    }
    if !link.file_type().is_symlink() {
        return Err(not_regular(link.file_type(), "refusing to replace it"));
    }
    let target = std::fs::metadata(path).map_err(|e| {
        std::io::Error::new(
            e.kind(),
            format!("it is a symbolic link to nothing that can be written ({e})"),
        )
    })?;
    if !target.is_file() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!(
                "it is a symbolic link to {}, not to a regular file (refusing to replace it)",
                kind_of(target.file_type())
            ),
        ));
    }
    Ok((std::fs::canonicalize(path)?, Some(target.permissions())))
}

/// Whether an output could be written at `path`: the same refusals as [`output_target`], and
/// the folder it goes in must exist. Commands ask before their work, so that a long run is
/// not thrown away at the end for a mistyped path.
pub fn check_output(path: &Path) -> std::io::Result<()> {
    output_target(path)?;
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    match std::fs::metadata(folder) {
        Ok(m) if m.is_dir() => Ok(()),
        Ok(_) => Err(std::io::Error::new(
            std::io::ErrorKind::NotADirectory,
            format!("{} is not a folder", folder.display()),
        )),
        Err(e) => Err(std::io::Error::new(
            e.kind(),
            format!("its folder {} cannot be used ({e})", folder.display()),
        )),
    }
}

/// The temporary name a file is written under before it is renamed into place.
pub fn temporary_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    path.with_file_name(format!(".{name}.partial-{}", std::process::id()))
}

/// Temporary files that exist now, so a signal handler can remove them.
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn pending() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    PENDING
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Removes every registered temporary file (a signal handler calls it before exiting).
pub fn remove_pending_files() {
    for path in pending().drain(..) {
        let _ = std::fs::remove_file(path);
    }
}

/// A temporary path registered for removal: removed when dropped unless [`Self::keep`] is
/// called (after it has been renamed into place).
#[derive(Debug)]
pub struct PendingPath {
    path: PathBuf,
    armed: bool,
}

impl PendingPath {
    pub fn register(path: PathBuf) -> Self {
        pending().push(path.clone());
        Self { path, armed: true }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The file is in place (renamed): nothing to remove.
    pub fn keep(mut self) {
        self.armed = false;
        pending().retain(|p| p != &self.path);
    }
}

impl Drop for PendingPath {
    fn drop(&mut self) {
        if self.armed {
            let _ = std::fs::remove_file(&self.path);
            pending().retain(|p| p != &self.path);
        }
    }
}

/// An output being written: a new temporary file beside its target, renamed over it by
/// [`Self::commit`], removed if dropped before.
#[derive(Debug)]
pub struct PendingFile {
    file: File,
    tmp: PendingPath,
    target: PathBuf,
    mode: Option<Permissions>,
}

impl PendingFile {
    /// Checks the target ([`output_target`]) and creates the temporary file.
    pub fn create(path: &Path) -> std::io::Result<Self> {
        let (target, mode) = output_target(path)?;
        let tmp = temporary_path(&target);
        let open = || File::options().write(true).create_new(true).open(&tmp);
        let file = match open() {
            // Left by an earlier process that had this pid and was killed outright.
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                std::fs::remove_file(&tmp)?;
                open()?
            }
            other => other?,
        };
        Ok(Self {
            file,
            tmp: PendingPath::register(tmp),
            target,
            mode,
        })
    }

    pub fn file(&mut self) -> &mut File {
        &mut self.file
    }

    /// The temporary path (for writers that open it themselves).
    pub fn temporary(&self) -> &Path {
        self.tmp.path()
    }

    /// Syncs the file, gives it the replaced file's mode and renames it into place.
    pub fn commit(self) -> std::io::Result<()> {
        self.file.sync_all()?;
        if let Some(mode) = &self.mode {
            std::fs::set_permissions(self.tmp.path(), mode.clone())?;
        }
        std::fs::rename(self.tmp.path(), &self.target)?;
        self.tmp.keep();
        Ok(())
    }
}

/// Writes `bytes` to a temporary file beside `path`, then renames it over `path`, so a reader
/// (or a user) never sees a half-written file under the final name.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut out = PendingFile::create(path)?;
    out.file().write_all(bytes)?;
    out.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("emberpath-io-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("scratch dir");
        dir
    }

    #[test]
    fn inputs_must_be_regular_files() {
        let e = open_input(Path::new("/dev/zero")).expect_err("a device");
        assert!(e.to_string().contains("character device"), "{e}");
        let e = read_input(Path::new("/")).expect_err("a directory");
        assert!(e.to_string().contains("directory"), "{e}");
        let dir = scratch("in");
        let f = dir.join("a.txt");
        std::fs::write(&f, "hello").expect("write");
        assert_eq!(read_input(&f).expect("regular"), b"hello");
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn outputs_replace_only_regular_files_and_keep_their_mode() {
        use std::os::unix::fs::PermissionsExt;
        let dir = scratch("out");
        let f = dir.join("out.txt");
        std::fs::write(&f, "old").expect("write");
        std::fs::set_permissions(&f, Permissions::from_mode(0o600)).expect("chmod");
        write_atomically(&f, b"new").expect("replace");
        assert_eq!(std::fs::read(&f).expect("read"), b"new");
        let mode = std::fs::metadata(&f).expect("meta").permissions().mode() & 0o777;
        assert_eq!(mode, 0o600);
        // A symlink to a file stays a symlink; the file behind it is replaced.
        let link = dir.join("link.txt");
        std::os::unix::fs::symlink(&f, &link).expect("symlink");
        write_atomically(&link, b"via link").expect("through the link");
        assert!(
            std::fs::symlink_metadata(&link)
                .expect("meta")
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read(&f).expect("read"), b"via link");
        // Directories, devices and links to them are refused, and nothing is left behind.
        let e = write_atomically(&dir, b"x").expect_err("a directory");
        assert!(e.to_string().contains("directory"), "{e}");
        let dev = dir.join("null");
        std::os::unix::fs::symlink("/dev/null", &dev).expect("symlink");
        let e = write_atomically(&dev, b"x").expect_err("a link to a device");
        assert!(e.to_string().contains("character device"), "{e}");
        let names: Vec<_> = std::fs::read_dir(&dir)
            .expect("list")
            .map(|e| e.expect("entry").file_name())
            .collect();
        assert_eq!(names.len(), 3, "{names:?}");
        assert!(!pending().iter().any(|p| p.starts_with(&dir)));
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn a_dropped_pending_file_is_removed() {
        let dir = scratch("drop");
        let target = dir.join("x.bin");
        let mut p = PendingFile::create(&target).expect("create");
        p.file().write_all(b"half").expect("write");
        let tmp = p.temporary().to_path_buf();
        assert!(tmp.exists());
        drop(p);
        assert!(!tmp.exists() && !target.exists());
        let _ = std::fs::remove_dir_all(dir);
    }
}
