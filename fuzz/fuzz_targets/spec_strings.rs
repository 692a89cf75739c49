//! Parameter strings: every choice of the parameter language (`som:15x15`, `svm:chi2`,
//! `window:50`, `cv`, ...; `placekit::spec`) parses or is an error, and what parses
//! round-trips (its canonical spelling parses back to the same value); CRFH descriptor strings
//! (`Lxx(8,28)+...`) the same, and the descriptor they give on a small image.
#![no_main]
use libfuzzer_sys::fuzz_target;
use placekit::vision::crfh::CrfhParams;

fuzz_target!(|data: &[u8]| {
    let Ok(spec) = std::str::from_utf8(data) else {
        return;
    };
    if let Err(e) = placekit::spec::round_trip_all(spec) {
        panic!("round trip: {e}");
    }
    if let Ok(p) = CrfhParams::parse(spec) {
        let again = CrfhParams::parse(&p.spec()).expect("a CRFH spec string parses back");
        assert_eq!(again.dimensions, p.dimensions, "`{spec}` -> `{}`", p.spec());
        let d = placekit::Descriptor::Crfh(p);
        if let Ok(mut describer) = placekit::Describer::new(&d) {
            let img = placekit::core::GrayImage::new(
                32,
                24,
                (0..32 * 24).map(|i| (i * 7 % 251) as u8).collect(),
            );
            if let Ok(img) = img {
                let _ = describer.describe_gray(&img);
            }
        }
    }
});
