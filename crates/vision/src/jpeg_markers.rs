//! A structural check of a JPEG file's marker sequence (ITU-T T.81, Annex B), run before the
//! pixels are decoded.
//!
//! Decoders, zune-jpeg's strict mode included, follow libjpeg in tolerating markers inside the
//! entropy-coded data and a missing end-of-image marker, so a file cut short or with overwritten
//! scan data still "decodes" to grey or garbage. This check walks the segments and the scans
//! byte by byte: it requires the start-of-image marker, segment lengths inside the file, only
//! byte stuffing (`FF 00`) and restart markers in their cyclic order (`FF D0` .. `FF D7`) within
//! a scan, a scan ended only by a marker that may follow one (another scan, tables, a comment,
//! application data, end of image), and an end-of-image marker. Bytes after the end of image are
//! ignored (some cameras append data there).

use std::fmt::Write as _;

const SOI: u8 = 0xD8;
const EOI: u8 = 0xD9;
const SOS: u8 = 0xDA;
const DRI: u8 = 0xDD;

/// Whether `m` is one of the restart markers RST0 .. RST7.
fn is_restart(m: u8) -> bool {
    (0xD0..=0xD7).contains(&m)
}

/// Whether the segment marker `m` may stand between two scans or between a scan and the end
/// (tables, restart interval, comment, application data, DNL).
fn may_follow_scan(m: u8) -> bool {
    matches!(m, 0xC4 | 0xCC | 0xDB | 0xDC | DRI | 0xFE | 0xE0..=0xEF)
}

/// Checks the marker structure of the JPEG file `bytes`; the error says what is wrong and at
/// which byte offset.
pub fn check(bytes: &[u8]) -> Result<(), String> {
    let at = |what: &str, offset: usize| {
        let mut s = String::from(what);
        let _ = write!(s, " (byte {offset} of {})", bytes.len());
        s
    };
    if bytes.len() < 4 || bytes[0] != 0xFF || bytes[1] != SOI {
        return Err("no JPEG start-of-image marker".into());
    }
    let mut i = 2;
    let mut restart_interval = 0u16;
    let mut frames = 0;
    loop {
        // A marker, possibly preceded by fill bytes 0xFF.
        if i >= bytes.len() {
            return Err(at(
                "truncated: the file ends before its end-of-image marker",
                i,
            ));
        }
        if bytes[i] != 0xFF {
            return Err(at("damaged: expected a marker", i));
        }
        while i < bytes.len() && bytes[i] == 0xFF {
            i += 1;
        }
        let Some(&marker) = bytes.get(i) else {
            return Err(at("truncated: the file ends inside a marker", i));
        };
        i += 1;
        match marker {
            EOI if frames == 0 => return Err(at("no image before the end-of-image marker", i)),
            EOI => return Ok(()),
            0x00 | SOI | 0xD0..=0xD7 => {
                return Err(at(
                    &format!("damaged: marker FF {marker:02X} out of place"),
                    i,
                ))
            }
            _ => {}
        }
        let Some(len) = bytes.get(i..i + 2) else {
            return Err(at("truncated: the file ends inside a segment header", i));
        };
        let len = u16::from_be_bytes([len[0], len[1]]) as usize;
        if len < 2 || i + len > bytes.len() {
            return Err(at(
                &format!("truncated or damaged: a segment of {len} bytes does not fit"),
                i,
            ));
        }
        let body = &bytes[i + 2..i + len];
        i += len;
        match marker {
            0xC0..=0xCF if !matches!(marker, 0xC4 | 0xC8 | 0xCC) => frames += 1,
            DRI if body.len() >= 2 => restart_interval = u16::from_be_bytes([body[0], body[1]]),
            SOS => {
                let components = body.first().copied().unwrap_or(0) as usize;
                if frames == 0 || !(1..=4).contains(&components) || body.len() != 4 + 2 * components
                {
                    return Err(at("damaged: a scan header that does not parse", i - len));
                }
                i = scan_end(bytes, i, restart_interval)
                    .map_err(|(what, offset)| at(what, offset))?;
                let next = bytes[i + 1];
                if !(next == SOS || next == EOI || may_follow_scan(next)) {
                    return Err(at(
                        &format!("damaged: marker FF {next:02X} inside the scan data"),
                        i,
                    ));
                }
            }
            _ => {}
        }
    }
}

/// The offset of the marker that ends the scan whose entropy-coded data starts at `i`.
fn scan_end(bytes: &[u8], mut i: usize, restart_interval: u16) -> Result<usize, (&str, usize)> {
    let mut next_restart = 0u8;
    loop {
        let Some(ff) = bytes[i..].iter().position(|&b| b == 0xFF) else {
            return Err(("truncated: the file ends inside the scan data", bytes.len()));
        };
        i += ff;
        // Fill bytes before a marker.
        let mut j = i + 1;
        while j < bytes.len() && bytes[j] == 0xFF {
            j += 1;
        }
        let Some(&m) = bytes.get(j) else {
            return Err(("truncated: the file ends inside the scan data", bytes.len()));
        };
        if m == 0x00 && j == i + 1 {
            i += 2;
        } else if is_restart(m) {
            if restart_interval == 0 || m != 0xD0 + next_restart {
                return Err(("damaged: a restart marker out of sequence", j - 1));
            }
            next_restart = (next_restart + 1) % 8;
            i = j + 1;
        } else {
            return Ok(j - 1);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A minimal structurally valid file: SOI, SOF0 (1x1, one component), SOS, data, EOI.
    fn minimal(data: &[u8]) -> Vec<u8> {
        let mut f = vec![0xFF, SOI];
        f.extend_from_slice(&[0xFF, 0xC0, 0, 11, 8, 0, 1, 0, 1, 1, 1, 0x11, 0]);
        f.extend_from_slice(&[0xFF, SOS, 0, 8, 1, 1, 0, 0, 63, 0]);
        f.extend_from_slice(data);
        f.extend_from_slice(&[0xFF, EOI]);
        f
    }

    #[test]
    fn accepts_stuffing_and_trailing_bytes() {
        assert_eq!(check(&minimal(&[0x12, 0xFF, 0x00, 0x34])), Ok(()));
        let mut f = minimal(&[1, 2, 3]);
        f.extend_from_slice(b"appended by a camera");
        assert_eq!(check(&f), Ok(()));
    }

    #[test]
    fn refuses_truncation_stray_markers_and_bad_restarts() {
        let f = minimal(&[1, 2, 3, 4]);
        for cut in 0..f.len() - 1 {
            assert!(check(&f[..cut]).is_err(), "cut at {cut}");
        }
        let err = check(&minimal(&[1, 0xFF, 0xC0, 2])).unwrap_err();
        assert!(err.contains("FF C0 inside the scan data"), "{err}");
        // Restart markers without a restart interval, or out of order.
        assert!(check(&minimal(&[1, 0xFF, 0xD0, 2])).is_err());
        let mut f = vec![0xFF, SOI, 0xFF, DRI, 0, 4, 0, 1];
        f.extend_from_slice(&minimal(&[1, 0xFF, 0xD0, 2, 0xFF, 0xD1, 3])[2..]);
        assert_eq!(check(&f), Ok(()));
        let mut g = vec![0xFF, SOI, 0xFF, DRI, 0, 4, 0, 1];
        g.extend_from_slice(&minimal(&[1, 0xFF, 0xD0, 2, 0xFF, 0xD3, 3])[2..]);
        assert!(check(&g).unwrap_err().contains("out of sequence"));
        assert!(check(b"not a jpeg").is_err());
    }
}
