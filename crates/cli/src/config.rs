//! The training flags as a [`TrainConfig`], the library's flat settings document: every flag
//! is one key of the same name, so that `--config run.toml` and the flags speak one language.
//! With `--config`, the file gives the settings and the flags typed on the command line
//! override it key by key.

use anyhow::{Context, Result};
use placekit::config::{TemporalConfig, TrainConfig};

use crate::args::ModelArgs;

impl ModelArgs {
    /// Every training flag as a configuration (the file's settings are not read).
    pub fn flags(&self) -> TrainConfig {
        self.settings.clone()
    }

    /// The run's configuration: `--config`'s file with the flags given on the command line
    /// (`given`, their keys) written over it, or the flags alone.
    pub fn config(&self) -> Result<TrainConfig> {
        let flags = self.flags();
        let Some(path) = &self.config else {
            return Ok(flags);
        };
        TrainConfig::read(path)?
            .overridden_by(&flags, &self.given)
            .with_context(|| format!("{}: the flags do not combine with it", path.display()))
    }
}

/// Sets the model's temporal integration from the temporal flags, when any is given.
pub(crate) fn apply_temporal(model: &mut placekit::Model, t: &TemporalConfig) -> Result<()> {
    if let Some(tm) = t.temporal()? {
        model.set_temporal(tm)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::{Args, Command};

    /// The long names of the training flags.
    fn flag_names() -> Vec<String> {
        ModelArgs::augment_args(Command::new("m"))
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
        let m = ModelArgs::augment_args(Command::new("m")).get_matches_from(["m"]);
        let args = ModelArgs::from_arg_matches(&m).unwrap();
        assert_eq!(args.flags(), TrainConfig::default());
    }
}
