//! CDR, the encoding of ROS 2 messages (OMG XCDR version 1, as rosbag2 stores them): a
//! four-byte encapsulation header (`00 01` little-endian, `00 00` big-endian, then two option
//! bytes), then the fields in order, each primitive aligned to its own size counted from the
//! end of the header; strings are a `u32` length that counts a closing NUL, the bytes, the
//! NUL; sequences a `u32` count, then the elements.
//!
//! Written here rather than taken from the `cdr` crate: that crate sizes a string or byte
//! sequence from its length field before checking that the message holds it (a damaged
//! message can ask for 4 GB), and copies `uint8[]` a byte at a time through serde. This
//! reader borrows byte sequences from the message and checks every length against what is
//! left first.

/// What is wrong with a message, for the caller to put a file and message number on.
pub type CdrError = String;

/// Reads one CDR message.
pub struct CdrReader<'a> {
    body: &'a [u8],
    pos: usize,
    little: bool,
}

impl<'a> CdrReader<'a> {
    /// A reader of `message` (encapsulation header included).
    pub fn new(message: &'a [u8]) -> Result<Self, CdrError> {
        let header = message
            .get(..4)
            .ok_or_else(|| format!("{} bytes: shorter than the CDR header", message.len()))?;
        let little = match (header[0], header[1]) {
            (0, 0) => false,
            (0, 1) => true,
            (a, b) => {
                return Err(format!(
                    "encapsulation {a:02x} {b:02x}: not plain CDR (00 00 or 00 01)"
                ))
            }
        };
        Ok(CdrReader {
            body: &message[4..],
            pos: 0,
            little,
        })
    }

    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], CdrError> {
        let left = self.body.len() - self.pos;
        if n > left {
            return Err(format!(
                "{what}: needs {n} bytes at offset {}, {left} left",
                self.pos + 4
            ));
        }
        let s = &self.body[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    fn align(&mut self, n: usize, what: &str) -> Result<(), CdrError> {
        let pad = (n - self.pos % n) % n;
        self.take(pad, what).map(|_| ())
    }

    fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N], CdrError> {
        self.align(N, what)?;
        let mut b = [0u8; N];
        b.copy_from_slice(self.take(N, what)?);
        if !self.little {
            b.reverse();
        }
        Ok(b)
    }

    /// A `uint8` (or `bool`, `char`).
    pub fn u8(&mut self, what: &str) -> Result<u8, CdrError> {
        Ok(self.take(1, what)?[0])
    }

    /// A `uint32`.
    pub fn u32(&mut self, what: &str) -> Result<u32, CdrError> {
        self.array::<4>(what).map(u32::from_le_bytes)
    }

    /// An `int32`.
    pub fn i32(&mut self, what: &str) -> Result<i32, CdrError> {
        self.array::<4>(what).map(i32::from_le_bytes)
    }

    /// A `float32`.
    pub fn f32(&mut self, what: &str) -> Result<f32, CdrError> {
        self.array::<4>(what).map(f32::from_le_bytes)
    }

    /// A `string` (UTF-8 as ROS 2 requires; the closing NUL dropped).
    pub fn string(&mut self, what: &str) -> Result<&'a str, CdrError> {
        let n = self.u32(what)? as usize;
        let bytes = self.take(n, what)?;
        let text = match bytes.split_last() {
            Some((0, text)) => text,
            Some(_) => return Err(format!("{what}: string without its closing NUL")),
            // Some writers give an empty string a zero length.
            None => &[],
        };
        std::str::from_utf8(text).map_err(|e| format!("{what}: not UTF-8 ({e})"))
    }

    /// A `uint8[]`, borrowed from the message.
    pub fn bytes(&mut self, what: &str) -> Result<&'a [u8], CdrError> {
        let n = self.u32(what)? as usize;
        self.take(n, what)
    }

    /// A `float32[]`.
    pub fn f32_seq(&mut self, what: &str) -> Result<Vec<f32>, CdrError> {
        let n = self.u32(what)? as usize;
        if n > 0 {
            self.align(4, what)?;
        }
        let raw = self.take(
            n.checked_mul(4)
                .ok_or_else(|| format!("{what}: {n} floats"))?,
            what,
        )?;
        Ok(raw
            .chunks_exact(4)
            .map(|c| {
                let b = [c[0], c[1], c[2], c[3]];
                if self.little {
                    f32::from_le_bytes(b)
                } else {
                    f32::from_be_bytes(b)
                }
            })
            .collect())
    }
}

/// Writes one CDR message, little-endian (what ROS 2 writes on x86 and ARM).
#[derive(Default)]
pub struct CdrWriter {
    out: Vec<u8>,
}

impl CdrWriter {
    /// A message with its encapsulation header.
    pub fn new() -> Self {
        CdrWriter {
            out: vec![0, 1, 0, 0],
        }
    }

    fn align(&mut self, n: usize) {
        while (self.out.len() - 4) % n != 0 {
            self.out.push(0);
        }
    }

    /// A primitive's little-endian bytes, aligned to its size.
    fn put<const N: usize>(&mut self, bytes: [u8; N]) -> &mut Self {
        self.align(N);
        self.out.extend_from_slice(&bytes);
        self
    }

    /// A `uint8`.
    pub fn u8(&mut self, v: u8) -> &mut Self {
        self.out.push(v);
        self
    }

    /// A `uint32`.
    pub fn u32(&mut self, v: u32) -> &mut Self {
        self.put(v.to_le_bytes())
    }

    /// An `int32`.
    pub fn i32(&mut self, v: i32) -> &mut Self {
        self.put(v.to_le_bytes())
    }

    /// A `float32`.
    pub fn f32(&mut self, v: f32) -> &mut Self {
        self.put(v.to_le_bytes())
    }

    /// A `float64`.
    pub fn f64(&mut self, v: f64) -> &mut Self {
        self.put(v.to_le_bytes())
    }

    /// A `string`.
    pub fn string(&mut self, s: &str) -> &mut Self {
        self.u32(s.len() as u32 + 1);
        self.out.extend_from_slice(s.as_bytes());
        self.out.push(0);
        self
    }

    /// A `uint8[]`.
    pub fn bytes(&mut self, b: &[u8]) -> &mut Self {
        self.u32(b.len() as u32);
        self.out.extend_from_slice(b);
        self
    }

    /// A `float32[]`.
    pub fn f32_seq(&mut self, v: &[f32]) -> &mut Self {
        self.u32(v.len() as u32);
        for &x in v {
            self.out.extend_from_slice(&x.to_le_bytes());
        }
        self
    }

    /// A `float64[]`.
    pub fn f64_seq(&mut self, v: &[f64]) -> &mut Self {
        self.u32(v.len() as u32);
        if !v.is_empty() {
            self.align(8);
        }
        for &x in v {
            self.out.extend_from_slice(&x.to_le_bytes());
        }
        self
    }

    /// A `string[]`.
    pub fn string_seq(&mut self, v: &[String]) -> &mut Self {
        self.u32(v.len() as u32);
        for s in v {
            self.string(s);
        }
        self
    }

    /// The message's bytes.
    pub fn finish(self) -> Vec<u8> {
        self.out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_round_trip_with_their_alignment() {
        let mut w = CdrWriter::new();
        w.u8(7)
            .u32(0xdead_beef)
            .string("map")
            .u8(1)
            .f32_seq(&[1.5, -2.0])
            .bytes(b"xyz")
            .i32(-3)
            .f64(0.25);
        let m = w.finish();
        // header, u8, 3 bytes padding, u32, string "map\0" (len 4), u8, 3 padding, len, 2 floats
        assert_eq!(&m[..4], &[0, 1, 0, 0]);
        assert_eq!(&m[4..12], &[7, 0, 0, 0, 0xef, 0xbe, 0xad, 0xde]);
        let mut r = CdrReader::new(&m).unwrap();
        assert_eq!(r.u8("a").unwrap(), 7);
        assert_eq!(r.u32("b").unwrap(), 0xdead_beef);
        assert_eq!(r.string("c").unwrap(), "map");
        assert_eq!(r.u8("d").unwrap(), 1);
        assert_eq!(r.f32_seq("e").unwrap(), vec![1.5, -2.0]);
        assert_eq!(r.bytes("f").unwrap(), b"xyz");
        assert_eq!(r.i32("g").unwrap(), -3);
    }

    #[test]
    fn big_endian_messages_read_too() {
        // 00 00 = CDR_BE; u32 1, then f32 1.0 big-endian.
        let m = [0, 0, 0, 0, 0, 0, 0, 1, 0x3f, 0x80, 0, 0];
        let mut r = CdrReader::new(&m).unwrap();
        assert_eq!(r.u32("n").unwrap(), 1);
        assert_eq!(r.f32("x").unwrap(), 1.0);
    }

    #[test]
    fn lengths_beyond_the_message_are_errors_not_allocations() {
        // A string claiming 4 GB.
        let m = [0, 1, 0, 0, 0xff, 0xff, 0xff, 0xff, b'a'];
        let e = CdrReader::new(&m).unwrap().string("frame_id").unwrap_err();
        assert!(
            e.contains("frame_id") && e.contains("4294967295 bytes"),
            "{e}"
        );
        let e = CdrReader::new(&m).unwrap().f32_seq("ranges").unwrap_err();
        assert!(e.contains("ranges"), "{e}");
        assert!(CdrReader::new(&[0, 1]).is_err());
        let e = CdrReader::new(&[0, 7, 0, 0]).err().unwrap();
        assert!(e.contains("not plain CDR"), "{e}");
        let e = CdrReader::new(&[0, 1, 0, 0, 2, 0, 0, 0, b'a', b'b'])
            .unwrap()
            .string("s")
            .unwrap_err();
        assert!(e.contains("NUL"), "{e}");
    }
}
