//! Descriptor spec strings (CRFH's `Lxx(8,28)+...`), and the descriptor they give on a small
//! image. The CLI's own strings (`som:15x15`, `window:50`) are parsed in the binary crate until
//! the parameter language moves into the library (issue 14).
#![no_main]
use libfuzzer_sys::fuzz_target;
use placekit::vision::crfh::CrfhParams;

fuzz_target!(|data: &[u8]| {
    let Ok(spec) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(p) = CrfhParams::parse(spec) {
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
