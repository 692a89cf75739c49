//! Image bytes -> decode (JPEG strict path, PNG, PNM) -> spatial CENTRIST: any bytes give a
//! descriptor or a named error. The pixel limit is lowered so that a header claiming a huge
//! image is refused rather than allocated.
#![no_main]
use libfuzzer_sys::fuzz_target;
use placekit::vision::decode::ImageLoader;
use std::path::Path;
use std::sync::OnceLock;

fuzz_target!(|data: &[u8]| {
    static DESCRIBER: OnceLock<placekit::Descriptor> = OnceLock::new();
    let d = DESCRIBER.get_or_init(|| {
        placekit::Descriptor::SpatialCentrist(placekit::vision::centrist::CentristParams::default())
    });
    let loader = ImageLoader {
        max_pixels: 4_000_000,
        ..ImageLoader::default()
    };
    if let Ok(img) = loader.decode_gray(data, Path::new("fuzz.img")) {
        if let Ok(mut describer) = placekit::Describer::new(d) {
            let _ = describer.describe_gray(&img);
        }
    }
});
