//! A run's training settings as given: a configuration file (`--config run.toml`), the
//! settings typed as flags, and which of them were typed, so that those, and only those,
//! override the file's values key by key.

use std::path::PathBuf;

use placekit_core::{Error, Result};

use super::TrainConfig;

/// Descriptor, codebook, classifier and temporal settings.
#[derive(Debug, Clone, Default)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct TrainSettings {
    /// Training settings from a TOML file whose keys are these flags' names (e.g.
    /// `descriptor = "gist"`, `codebook = "som:15x15"`, `C = 10`, `integrate = "window:50"`);
    /// flags given on the command line override its values.
    #[cfg_attr(feature = "cli", arg(long))]
    pub config: Option<PathBuf>,
    /// The settings given on the command line, by key (the CLI fills it in from the parsed
    /// arguments).
    #[cfg_attr(feature = "cli", arg(skip))]
    pub given: Vec<String>,
    /// Every training setting, each declared once.
    #[cfg_attr(feature = "cli", command(flatten))]
    pub settings: TrainConfig,
}

impl TrainSettings {
    /// The run's configuration: the file's settings with the given ones written over it, or
    /// the settings alone without a file.
    pub fn config(&self) -> Result<TrainConfig> {
        let Some(path) = &self.config else {
            return Ok(self.settings.clone());
        };
        TrainConfig::read(path)?
            .overridden_by(&self.settings, &self.given)
            .map_err(|e| match e {
                Error::InvalidParameter { name, message } => Error::InvalidParameter {
                    name,
                    message: format!(
                        "{}: the flags do not combine with it: {message}",
                        path.display()
                    ),
                },
                e => e,
            })
    }
}

/// The CLI's training flags against the document's keys (with the `cli` feature, where the
/// settings are flags).
#[cfg(all(test, feature = "cli"))]
mod tests {
    use super::*;
    use clap::{Args, Command};

    /// The long names of the training flags.
    fn flag_names() -> Vec<String> {
        TrainSettings::augment_args(Command::new("m"))
            .get_arguments()
            .filter_map(|a| a.get_long().map(str::to_string))
            .filter(|l| l != "config")
            .collect()
    }

    #[test]
    fn every_training_flag_is_a_config_key_of_the_same_name() {
        let mut keys = TrainConfig::keys();
        let mut flags = flag_names();
        keys.sort();
        flags.sort();
        assert_eq!(keys, flags);
    }

    #[test]
    fn the_flags_defaults_are_the_configs_defaults() {
        use clap::FromArgMatches;
        let m = TrainSettings::augment_args(Command::new("m")).get_matches_from(["m"]);
        let args = TrainSettings::from_arg_matches(&m).unwrap();
        assert_eq!(args.settings, TrainConfig::default());
    }
}
