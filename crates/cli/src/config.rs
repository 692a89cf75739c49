//! The training flags as a [`TrainConfig`], the library's flat settings document: every flag
//! is one key of the same name, so that `--config run.toml` and the flags speak one language.
//! With `--config`, the file gives the settings and the flags typed on the command line
//! override it key by key.

use anyhow::{Context, Result};
use placekit::config::TrainConfig;

use crate::args::{DescriptorArgs, ModelArgs, TemporalArgs};

impl DescriptorArgs {
    /// Writes the descriptor flags into `c`.
    pub fn apply(&self, c: &mut TrainConfig) {
        c.descriptor = self.descriptor;
        c.mozos_cut = self.mozos_cut;
        c.mozos_beams_only = self.mozos_beams_only;
        c.mozos_lines = self.mozos_lines;
        c.mozos_fourier = self.mozos_fourier;
        c.parts = self.parts.clone();
        c.hoc_layer = self.hoc_layer;
        c.hoc_long_range = self.hoc_long_range;
        c.hoc_align = self.hoc_align;
        c.hoc_orientations = self.hoc_orientations;
        c.hoc_types = self.hoc_types;
        c.grid = self.grid;
        c.no_sobel = self.no_sobel;
        c.drop_extremes = self.drop_extremes;
        c.gist_orientations = self.gist_orientations.clone();
        c.gist_blocks = self.gist_blocks;
        c.gist_size = self.gist_size;
        c.gist_grey = self.gist_grey;
        c.pyramid_levels = self.pyramid_levels;
        c.pyramid_sobel = self.pyramid_sobel;
        c.pyramid_keep_extremes = self.pyramid_keep_extremes;
        c.crfh = self.crfh.clone();
        c.crfh_border = self.crfh_border;
        c.crfh_min_value = self.crfh_min_value;
        c.combine = self.combine.clone();
    }

    /// The descriptor these flags choose.
    pub fn descriptor(&self) -> Result<placekit::Descriptor> {
        let mut c = TrainConfig::default();
        self.apply(&mut c);
        Ok(c.descriptor()?)
    }
}

impl TemporalArgs {
    /// Writes the temporal flags into `c`.
    pub fn apply(&self, c: &mut TrainConfig) {
        c.integrate = self.integrate;
        c.p_stay = self.p_stay;
        c.reset = self.reset;
        c.cusum_drift = self.cusum_drift;
        c.cusum_threshold = self.cusum_threshold;
        c.no_filter = self.no_filter;
    }

    /// The temporal integrator these flags choose (`None`: none chosen).
    pub fn temporal(&self) -> Result<Option<placekit::TemporalModel>> {
        let mut c = TrainConfig::default();
        self.apply(&mut c);
        Ok(c.temporal()?)
    }
}

impl ModelArgs {
    /// Every training flag as a configuration (the file's settings are not read).
    pub fn flags(&self) -> TrainConfig {
        let mut c = TrainConfig::default();
        self.descriptor.apply(&mut c);
        self.temporal.apply(&mut c);
        c.codebook = self.codebook;
        c.classifier = self.classifier;
        c.rounds = self.rounds;
        c.rounds_grid = self.rounds_grid.clone();
        c.boost_order = self.boost_order.clone();
        c.calibration_folds = self.calibration_folds;
        c.svm_c = self.svm_c;
        c.gamma = self.gamma;
        c.gamma_grid = self.gamma_grid.clone();
        c.c_grid = self.c_grid.clone();
        c.folds = self.folds;
        c.folds_by = self.folds_by;
        c.cv_score = self.cv_score;
        c.class_weights = self.class_weights.clone();
        c.svm_solver = self.svm_solver;
        c.map_order = self.map_order;
        c.svm_eps = self.svm_eps;
        c.svm_cache_mb = self.svm_cache_mb;
        c.no_shrinking = self.no_shrinking;
        c.power = self.power.clone();
        c.block_pca = self.block_pca;
        c.standardise = self.standardise;
        c.standardise_input = self.standardise_input;
        c.scale = self.scale;
        c.combine_kernels = self.combine_kernels.clone();
        c.combine_weights = self.combine_weights.clone();
        c.k = self.k;
        c.max_iter = self.max_iter;
        c.seed = self.seed;
        c.pca = self.pca;
        c.som_epochs = self.som_epochs;
        c.som_training = self.som_training;
        c.som_init = self.som_init;
        c.alpha = self.alpha;
        c.prior = self.prior;
        c.width = self.width;
        c.mirror_training = self.mirror_training;
        c.max_pixels = self.max_pixels;
        c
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
pub(crate) fn apply_temporal(model: &mut placekit::Model, t: &TemporalArgs) -> Result<()> {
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
        let value = serde_json::to_value(TrainConfig::default()).unwrap();
        let mut keys: Vec<String> = value.as_object().unwrap().keys().cloned().collect();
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
