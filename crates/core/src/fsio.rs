//! Writing files safely: to a temporary name beside the target, then renamed, so a crash or a
//! full disk never leaves a half-written model, report or plot under the real name.
//!
//! A target that is a symbolic link is written through (the link stays, its target gets the new
//! content). A target that exists and is not a regular file — a device such as `/dev/null`, a
//! FIFO, `/dev/stdout` — is written in place: renaming over it would replace the node (as
//! root, `--out /dev/null` would leave a regular file there) and a FIFO's reader would get
//! nothing. A folder is refused with a named error. Temporary files left by a writer that was killed (`NAME.<pid>.tmp` whose process
//! is gone) are removed by the next write of the same target. [`check_output`] checks a path
//! before the work that will fill it starts.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// The temporary name used by process `pid` while writing `path`.
fn temporary_name(path: &Path, pid: u32) -> PathBuf {
    let mut name = path
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    name.push(format!(".{pid}.tmp"));
    path.with_file_name(name)
}

/// Where a write to `path` lands: the final target of a chain of symbolic links, or `path`.
fn write_target(path: &Path) -> PathBuf {
    let mut p = path.to_path_buf();
    // As many hops as the kernel follows (Linux: 40); a loop then fails at the write.
    for _ in 0..40 {
        match std::fs::read_link(&p) {
            Ok(target) => {
                p = match p.parent() {
                    Some(dir) if target.is_relative() => dir.join(target),
                    _ => target,
                }
            }
            Err(_) => break,
        }
    }
    p
}

/// Whether process `pid` is running (Linux: its `/proc` entry; elsewhere assumed running, so
/// nothing is removed).
fn process_alive(pid: u32) -> bool {
    let proc = Path::new("/proc");
    !proc.is_dir() || proc.join(pid.to_string()).exists()
}

/// Removes `target`'s temporary files left by processes that no longer run.
fn remove_stale_temporaries(target: &Path) {
    let (Some(dir), Some(name)) = (target.parent(), target.file_name()) else {
        return;
    };
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    let Some(name) = name.to_str() else {
        return;
    };
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let file = entry.file_name();
        let Some(pid) = file
            .to_str()
            .and_then(|f| f.strip_prefix(name))
            .and_then(|f| f.strip_prefix('.'))
            .and_then(|f| f.strip_suffix(".tmp"))
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        if pid != std::process::id() && !process_alive(pid) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// Writes `bytes` to `path` atomically (temporary file, flush, rename), through a symbolic
/// link if `path` is one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes).map_err(|e| Error::io(path, e))?;
    f.commit()
}

/// A file written in pieces (a bag, a long log) under a temporary name beside its target, and
/// renamed to the target by [`AtomicFile::commit`]: until then the target is untouched, and a
/// file dropped without a commit (an error on the way) removes its temporary. Writes through a
/// symbolic link as [`write_atomic`] does.
pub struct AtomicFile {
    file: Option<std::io::BufWriter<std::fs::File>>,
    /// The temporary and the regular file it becomes; `None` for a target written in place.
    rename: Option<(PathBuf, PathBuf)>,
    path: PathBuf,
}

/// What is at `path`, links followed: `Some(true)` a regular file, `Some(false)` something
/// else that is not a folder (a device, a FIFO, a socket), `None` nothing; a folder is an
/// error.
fn existing_kind(path: &Path) -> Result<Option<bool>> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => Err(Error::Output {
            path: path.to_path_buf(),
            message: "it is a folder; give a file name".into(),
        }),
        Ok(m) => Ok(Some(m.is_file())),
        Err(_) => Ok(None),
    }
}

impl AtomicFile {
    /// Starts writing `path`.
    pub fn create(path: &Path) -> Result<Self> {
        if existing_kind(path)? == Some(false) {
            // A device or a FIFO: opened as it is (the kernel follows the links), not replaced.
            let file = std::fs::OpenOptions::new()
                .write(true)
                .open(path)
                .map_err(|e| Error::io(path, e))?;
            return Ok(AtomicFile {
                file: Some(std::io::BufWriter::new(file)),
                rename: None,
                path: path.to_path_buf(),
            });
        }
        let target = write_target(path);
        remove_stale_temporaries(&target);
        let tmp = temporary_name(&target, std::process::id());
        let file = std::fs::File::create(&tmp).map_err(|e| Error::io(path, e))?;
        Ok(AtomicFile {
            file: Some(std::io::BufWriter::new(file)),
            rename: Some((tmp, target)),
            path: path.to_path_buf(),
        })
    }

    /// Flushes, syncs and renames the file to its target (a target written in place is
    /// flushed only).
    pub fn commit(mut self) -> Result<()> {
        let rename = self.rename.take();
        let result = (|| {
            let f = self
                .file
                .take()
                .ok_or_else(|| std::io::Error::other("already committed"))?;
            let f = f.into_inner().map_err(|e| e.into_error())?;
            match &rename {
                Some((tmp, target)) => {
                    f.sync_all()?;
                    std::fs::rename(tmp, target)
                }
                None => Ok(()),
            }
        })();
        result.map_err(|e| {
            if let Some((tmp, _)) = &rename {
                let _ = std::fs::remove_file(tmp);
            }
            Error::io(&self.path, e)
        })
    }

    fn file(&mut self) -> std::io::Result<&mut std::io::BufWriter<std::fs::File>> {
        self.file
            .as_mut()
            .ok_or_else(|| std::io::Error::other("the file was committed"))
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.file()?.write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file()?.flush()
    }
}

impl std::io::Seek for AtomicFile {
    fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
        self.file()?.seek(pos)
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if let (Some(_), Some((tmp, _))) = (self.file.take(), &self.rename) {
            let _ = std::fs::remove_file(tmp);
        }
    }
}

/// Whether `a` and `b` name the same existing file (after links).
fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// Checks, before any work, that [`write_atomic`] can write `path`: it is not a folder, its
/// folder exists and accepts new files (a probe file is created and removed), and it is none
/// of `inputs` (`eval --model M --json M` would replace the model with a report). A device or
/// a FIFO, written in place, needs none of that.
pub fn check_output(path: &Path, inputs: &[&Path]) -> Result<()> {
    let err = |message: String| Error::Output {
        path: path.to_path_buf(),
        message,
    };
    if existing_kind(path)? == Some(false) {
        return Ok(());
    }
    let target = write_target(path);
    if target.is_dir() {
        return Err(err("it is a folder; give a file name".into()));
    }
    if let Some(input) = inputs.iter().find(|i| same_file(i, &target)) {
        return Err(err(format!(
            "it is the input {}, which the output would replace",
            input.display()
        )));
    }
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(err(format!("the folder {} does not exist", dir.display())));
    }
    let probe = temporary_name(&target, std::process::id()).with_extension("probe");
    match std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
    {
        Ok(_) => {
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(e) => Err(err(format!(
            "cannot create files in {}: {e}",
            dir.display()
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_and_replaces_without_leaving_temporaries() {
        let dir = std::env::temp_dir().join(format!("placekit-fsio-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        let left: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
        assert_eq!(left.len(), 1);
        // A target in a missing folder fails with the path in the message.
        let e = write_atomic(&dir.join("missing/b.txt"), b"x").unwrap_err();
        assert!(e.to_string().contains("missing"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn stale_temporaries_are_removed_and_live_ones_kept() {
        let dir = std::env::temp_dir().join(format!("placekit-stale-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("m.placekit");
        // pid 1 (init) runs; no process has pid u32::MAX - 1.
        let dead = temporary_name(&p, u32::MAX - 1);
        let alive = temporary_name(&p, 1);
        let other = dir.join("other.placekit.4242424.tmp");
        for f in [&dead, &alive, &other] {
            std::fs::write(f, b"half").unwrap();
        }
        write_atomic(&p, b"new").unwrap();
        assert!(!dead.exists(), "the dead writer's file is gone");
        assert!(alive.exists(), "pid 1 runs: its file stays");
        assert!(other.exists(), "another target's file stays");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn symbolic_links_are_written_through() {
        let dir = std::env::temp_dir().join(format!("placekit-link-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("real")).unwrap();
        let real = dir.join("real/model.placekit");
        std::fs::write(&real, b"old").unwrap();
        let link = dir.join("current.placekit");
        std::os::unix::fs::symlink("real/model.placekit", &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read(&real).unwrap(), b"new");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn devices_and_fifos_are_written_in_place_and_folders_refused() {
        use std::os::unix::fs::FileTypeExt;
        let dir = std::env::temp_dir().join(format!("placekit-fifo-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let fifo = dir.join("pipe");
        let made = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .expect("mkfifo runs");
        assert!(made.success());
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read(&fifo).unwrap())
        };
        check_output(&fifo, &[]).unwrap();
        write_atomic(&fifo, b"belief").unwrap();
        // Checked before joining: a reader left on a replaced FIFO would wait for ever.
        let kind = std::fs::symlink_metadata(&fifo).unwrap().file_type();
        assert!(kind.is_fifo(), "the FIFO is still a FIFO");
        assert_eq!(
            reader.join().unwrap(),
            b"belief",
            "the reader gets the bytes"
        );
        // A character device (through a symbolic link, as /dev/stdout is one).
        let link = dir.join("null");
        std::os::unix::fs::symlink("/dev/null", &link).unwrap();
        write_atomic(&link, b"gone").unwrap();
        assert!(std::fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device());
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        // Nothing else was created beside them.
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2);
        // A folder is a named error, for the writer as for the check.
        let e = write_atomic(&dir, b"x").unwrap_err().to_string();
        assert!(e.contains("is a folder"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn outputs_are_checked_before_the_work() {
        let dir = std::env::temp_dir().join(format!("placekit-check-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let input = dir.join("in.placekit");
        std::fs::write(&input, b"model").unwrap();
        assert!(check_output(&dir.join("out.json"), &[&input]).is_ok());
        let msg = |p: &Path| check_output(p, &[&input]).unwrap_err().to_string();
        assert!(msg(&input).contains("which the output would replace"));
        assert!(msg(&dir).contains("is a folder"));
        assert!(msg(&dir.join("missing/out.json")).contains("does not exist"));
        // Nothing is left behind by the probes.
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
