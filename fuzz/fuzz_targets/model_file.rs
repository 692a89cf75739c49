//! Model files: any bytes give a model or a named error, never a panic, an abort or an
//! allocation beyond the input's size. With the first byte odd, a format-2-to-5 envelope's
//! payload length and checksum are recomputed over the mutated payload, and a format-6 file is
//! read without its checksum check, so that the decoders (postcard; the document reader and
//! safetensors; then the model's consistency checks) see the mutations instead of the checksum
//! catching them.
#![no_main]
use libfuzzer_sys::fuzz_target;

/// FNV-1a 64, the envelope's checksum.
fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01B3);
    }
    h
}

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let mut bytes = rest.to_vec();
    if mode & 1 == 1 && bytes.len() >= 28 {
        let len = (bytes.len() - 28) as u64;
        bytes[12..20].copy_from_slice(&len.to_le_bytes());
        let sum = fnv1a64(&bytes[28..]);
        bytes[20..28].copy_from_slice(&sum.to_le_bytes());
    }
    let path = std::path::Path::new("fuzz.placekit");
    if mode & 1 == 1 {
        let _ = placekit::model_file::from_bytes_unverified(&bytes, path);
    } else {
        let _ = placekit::model_file::from_bytes(&bytes, path);
    }
});
