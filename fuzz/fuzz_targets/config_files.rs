//! Training configuration files (`placekit train --config run.toml`; issue 29): any text is
//! parsed by `TrainConfig::from_toml` or refused with a message, never a panic; what parses
//! round-trips through `to_toml` to the same configuration (NaN aside: NaN != NaN), merges
//! with flags (`overridden_by`, as the CLI does with every key) to the same value, and turns
//! into the library's checked parameters (`to_params`) or a named error. A part library file
//! named by `parts` is not read (the path is cleared): the target fuzzes the settings, not
//! the file system.
#![no_main]
use libfuzzer_sys::fuzz_target;
use placekit::config::TrainConfig;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(mut config) = TrainConfig::from_toml(text) else {
        return;
    };
    config.describe.parts = None;
    let written = config.to_toml().expect("a configuration read from TOML writes as TOML");
    let again = TrainConfig::from_toml(&written).expect("what placekit writes, it reads");
    let nan_free = !written.contains("nan");
    if nan_free {
        assert_eq!(again, config, "round trip of\n{written}");
    }
    let keys = TrainConfig::keys();
    let merged = TrainConfig::default()
        .overridden_by(&config, &keys)
        .expect("every key of a read configuration merges");
    if nan_free {
        assert_eq!(merged, config, "merge of\n{written}");
    }
    let _ = config.to_params();
    let _ = config.with_laser_defaults().to_params();
});
