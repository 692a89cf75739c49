//! Reading input files within bounds (issue 29, class 3): every file a user names is read
//! through here, with a byte limit of its kind, so that `/dev/zero`, `/dev/urandom`, a FIFO
//! that never ends or a decompression bomb is an error naming the file, not gigabytes of
//! memory or a command that never returns. A regular file is measured before it is read; a
//! stream is read at most one byte past its limit. A text file is refused at its first NUL
//! byte (no text format placekit reads has one; a binary file or a device of zeros meets it
//! within a few bytes), and a binary file's first bytes are checked against its format before
//! the rest is read.

use std::io::Read;
use std::path::Path;

use crate::error::{Error, Result};

/// What a file is and how much of it may be read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Bound {
    /// What the file is, for errors (`laser log`, `model file`).
    pub what: &'static str,
    /// The most bytes read (after decompression).
    pub bytes: u64,
}

/// Laser logs, label files and DR room files (4 GiB: the largest real log is ~20 MB gzipped).
pub const LOG: Bound = Bound {
    what: "laser log",
    bytes: 4 << 30,
};
/// Sequences, lists of images and timeline files (256 MiB: ~3 million frame lines).
pub const SEQUENCE: Bound = Bound {
    what: "sequence or list file",
    bytes: 256 << 20,
};
/// JSON documents: floor plans, part libraries, reports (256 MiB).
pub const DOCUMENT: Bound = Bound {
    what: "JSON document",
    bytes: 256 << 20,
};
/// Images (1 GiB of compressed bytes; the pixel limit bounds what they decode to).
pub const IMAGE: Bound = Bound {
    what: "image file",
    bytes: 1 << 30,
};
/// Model files (8 GiB).
pub const MODEL: Bound = Bound {
    what: "model file",
    bytes: 8 << 30,
};

/// How many bytes are read before the first-bytes check of a binary file.
const HEAD: usize = 64;
/// Bytes read at a time.
const PIECE: usize = 1 << 20;

/// A byte count as people say it: `4 GiB`, `64 KiB`, `1000 bytes`.
fn amount(bytes: u64) -> String {
    match bytes {
        b if b >= 1 << 30 && b % (1 << 30) == 0 => format!("{} GiB", b >> 30),
        b if b >= 1 << 20 && b % (1 << 20) == 0 => format!("{} MiB", b >> 20),
        b if b >= 1 << 10 && b % (1 << 10) == 0 => format!("{} KiB", b >> 10),
        b => format!("{b} bytes"),
    }
}

fn too_long(path: &Path, bound: Bound, size: Option<u64>) -> Error {
    let size = size.map_or_else(|| "more".to_string(), |s| format!("{s} bytes"));
    Error::dataset(
        path,
        None,
        format!(
            "{size}, over the {} a {} may hold (a damaged file, a device or a stream that does not end?)",
            amount(bound.bytes),
            bound.what
        ),
    )
}

/// The size of `path` when it is a regular file, checked against `bound` before reading.
fn check_size(path: &Path, bound: Bound) -> Result<Option<u64>> {
    let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    if meta.is_file() && meta.len() > bound.bytes {
        return Err(too_long(path, bound, Some(meta.len())));
    }
    Ok(meta.is_file().then_some(meta.len()))
}

/// Reads `input` (the content of `path`) to its end, at most `bound.bytes`: text when `text`
/// (an error at the first NUL byte), else binary with `head` checking the first bytes.
/// `expected` is how many bytes there probably are (a regular file's size, a gzip member's
/// stated size): the buffer is reserved for them once, and each piece is read straight into
/// it.
fn read_within(
    path: &Path,
    mut input: impl Read,
    bound: Bound,
    text: bool,
    head: &dyn Fn(&[u8]) -> std::result::Result<(), String>,
    expected: Option<u64>,
) -> Result<Vec<u8>> {
    // One byte more than expected, so that the read which meets the end does not grow it.
    let reserve = expected.map_or(0, |e| e.min(bound.bytes).saturating_add(1));
    let mut bytes = Vec::with_capacity(usize::try_from(reserve).unwrap_or(0));
    let mut checked = false;
    loop {
        let want = if checked { PIECE } else { HEAD };
        let old = bytes.len();
        match (&mut input).take(want as u64).read_to_end(&mut bytes) {
            Ok(0) => break,
            Ok(_) => {}
            Err(e) => return Err(Error::io(path, e)),
        }
        if text && bytes[old..].contains(&0) {
            let at = bytes[old..].iter().position(|&b| b == 0).unwrap_or(0);
            return Err(Error::dataset(
                path,
                None,
                format!(
                    "byte {} is NUL: not a text file (a {} is text)",
                    old + at,
                    bound.what
                ),
            ));
        }
        if bytes.len() as u64 > bound.bytes {
            return Err(too_long(path, bound, None));
        }
        if !checked && bytes.len() >= HEAD {
            head(&bytes).map_err(|m| Error::dataset(path, None, m))?;
            checked = true;
        }
    }
    if !checked {
        head(&bytes).map_err(|m| Error::dataset(path, None, m))?;
    }
    Ok(bytes)
}

/// Reads the text file at `path` within `bound`; UTF-8 required.
pub fn read_text(path: &Path, bound: Bound) -> Result<String> {
    let size = check_size(path, bound)?;
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    read_text_from(path, file, bound, size)
}

/// Reads text from `input` (the content of `path`, e.g. a gunzipping reader over it) within
/// `bound`; UTF-8 required. `expected` is how long it probably is (a hint, not a limit).
pub fn read_text_from(
    path: &Path,
    input: impl Read,
    bound: Bound,
    expected: Option<u64>,
) -> Result<String> {
    let bytes = read_within(path, input, bound, true, &|_| Ok(()), expected)?;
    String::from_utf8(bytes).map_err(|e| Error::dataset(path, None, format!("not UTF-8 text: {e}")))
}

/// Reads the binary file at `path` within `bound`; `head` checks its first bytes (at most 64,
/// all of a shorter file) before the rest is read, and its message names what they lack.
pub fn read_binary(
    path: &Path,
    bound: Bound,
    head: &dyn Fn(&[u8]) -> std::result::Result<(), String>,
) -> Result<Vec<u8>> {
    let size = check_size(path, bound)?;
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    read_within(path, file, bound, false, head, size)
}

/// The lines of a stream (standard input), each at most `max` bytes without its newline: a
/// longer line is an error naming `name` and the line, not an allocation that grows while the
/// stream lasts (`--list - < /dev/zero`).
pub struct BoundedLines<R> {
    input: R,
    name: &'static str,
    max: usize,
    line: usize,
    done: bool,
}

impl<R: std::io::BufRead> BoundedLines<R> {
    /// The lines of `input`, named `name` in errors.
    pub fn new(input: R, name: &'static str, max: usize) -> Self {
        BoundedLines {
            input,
            name,
            max,
            line: 0,
            done: false,
        }
    }
}

impl<R: std::io::BufRead> Iterator for BoundedLines<R> {
    type Item = Result<Vec<u8>>;

    fn next(&mut self) -> Option<Result<Vec<u8>>> {
        if self.done {
            return None;
        }
        self.line += 1;
        let mut buf = Vec::new();
        let limit = self.max as u64 + 2;
        match std::io::BufRead::read_until(&mut (&mut self.input).take(limit), b'\n', &mut buf) {
            Ok(0) => {
                self.done = true;
                None
            }
            Ok(_) => {
                if buf.last() == Some(&b'\n') {
                    buf.pop();
                }
                if buf.len() > self.max {
                    self.done = true;
                    return Some(Err(Error::dataset(
                        self.name,
                        Some(self.line),
                        format!(
                            "a line over {}: a list holds one path per line",
                            amount(self.max as u64)
                        ),
                    )));
                }
                Some(Ok(buf))
            }
            Err(e) => {
                self.done = true;
                Some(Err(Error::io(self.name, e)))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SMALL: Bound = Bound {
        what: "test file",
        bytes: 1000,
    };

    #[test]
    fn endless_or_binary_input_is_refused_early_and_text_within_bounds_reads() {
        let p = Path::new("in.txt");
        // A stream of zeros (`/dev/zero`) stops at its first byte.
        let e = read_text_from(p, std::io::repeat(0), LOG, None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("in.txt") && e.contains("byte 0 is NUL"), "{e}");
        // Endless text stops one piece past the bound.
        let e = read_text_from(p, std::io::repeat(b'a'), SMALL, None)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("over the 1000 bytes a test file may hold"),
            "{e}"
        );
        assert_eq!(
            read_text_from(p, &b"a\nb\n"[..], SMALL, None).unwrap(),
            "a\nb\n"
        );
        // A NUL past the first piece is named by its offset in the file, whatever the hint.
        let mut late = vec![b'x'; PIECE + 100];
        late[PIECE + 37] = 0;
        for hint in [None, Some(10), Some(late.len() as u64), Some(1 << 40)] {
            let e = read_text_from(p, &late[..], LOG, hint)
                .unwrap_err()
                .to_string();
            assert!(e.contains(&format!("byte {} is NUL", PIECE + 37)), "{e}");
        }
        let e = read_text_from(p, &[0xffu8, 0xfe][..], SMALL, None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("not UTF-8"), "{e}");
        // A binary file's first bytes are checked before the rest is read.
        let magic = |b: &[u8]| {
            if b.starts_with(b"MAGIC") {
                Ok(())
            } else {
                Err("no MAGIC".to_string())
            }
        };
        let e = read_within(p, std::io::repeat(0), MODEL, false, &magic, None).unwrap_err();
        assert!(e.to_string().contains("no MAGIC"), "{e}");
        let mut good = b"MAGIC".to_vec();
        good.extend(std::iter::repeat_n(7u8, 5000));
        assert_eq!(
            read_within(p, &good[..], MODEL, false, &magic, Some(3)).unwrap(),
            good
        );
        assert!(read_within(p, &b"MAG"[..], MODEL, false, &magic, None).is_err());
        let e = read_within(p, &good[..], SMALL, false, &magic, None).unwrap_err();
        assert!(e.to_string().contains("a test file may hold"), "{e}");
    }

    #[test]
    fn stream_lines_are_bounded() {
        let lines: Vec<_> = BoundedLines::new(&b"a\nbb\n\nccc"[..], "stdin", 3)
            .map(|l| l.unwrap())
            .collect();
        assert_eq!(
            lines,
            [b"a".to_vec(), b"bb".to_vec(), vec![], b"ccc".to_vec()]
        );
        let mut endless =
            BoundedLines::new(std::io::BufReader::new(std::io::repeat(b'x')), "stdin", 100);
        let e = endless.next().unwrap().unwrap_err().to_string();
        assert!(
            e.contains("stdin:1") && e.contains("a line over 100 bytes"),
            "{e}"
        );
        assert!(endless.next().is_none());
        // A line of exactly the bound, with or without its newline, is read.
        let exact: Vec<_> = BoundedLines::new(&b"xyz\nxyz"[..], "stdin", 3).collect();
        assert!(exact.iter().all(|l| l.is_ok()) && exact.len() == 2);
    }

    #[test]
    fn a_regular_file_over_its_bound_is_refused_from_its_size() {
        let d = std::env::temp_dir().join(format!("placekit-bounded-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let f = d.join("big.txt");
        std::fs::write(&f, vec![b'x'; 2000]).unwrap();
        let e = read_text(&f, SMALL).unwrap_err().to_string();
        assert!(e.contains("2000 bytes, over the"), "{e}");
        assert_eq!(read_text(&f, LOG).unwrap().len(), 2000);
        std::fs::remove_dir_all(&d).unwrap();
    }
}
