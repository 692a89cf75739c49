//! Sequence and label files: sequence CSV, VPC label.txt, COLD places.lst.
#![no_main]
use libfuzzer_sys::fuzz_target;
use placekit::eval::dataset::Sequence;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Some((&which, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    let base = Path::new("/data");
    let _ = match which % 3 {
        0 => Sequence::parse_csv(text, base, Path::new("s.csv")),
        1 => Sequence::parse_vpc_labels(text, Path::new("label.txt")),
        _ => Sequence::parse_cold_places(text, base, Path::new("places.lst")),
    };
});
