//! Laser data: CARMEN logs, DR files, timed label files (strict and lenient).
#![no_main]
use libfuzzer_sys::fuzz_target;
use placekit::laser::io::{carmen, dr, labels::TimedLabels, ReadOptions};
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Some((&which, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    let read = ReadOptions {
        lenient: which & 4 != 0,
    };
    match which % 3 {
        0 => {
            let options = carmen::CarmenOptions {
                read,
                ..Default::default()
            };
            let _ = carmen::parse(text, Path::new("f.log"), options);
        }
        1 => {
            let _ = dr::parse(text, Path::new("room.txt"), read);
        }
        _ => {
            let _ = TimedLabels::parse(text, Path::new("l.csv"), read);
        }
    }
});
