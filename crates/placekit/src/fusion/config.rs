//! A fusion's settings as a file (TOML): which models, their weights, the class map and the
//! switch rate, so that a fusion learned on training tours ships to a robot as one file
//! beside its models.
//!
//! ```toml
//! models = ["camera.placekit", "laser.placekit"]   # relative to this file
//! weights = [0.62, 1.10]                             # absent: all 1 (the product)
//! switch_rate = 0.1005                               # place changes per second
//! [class_map]
//! entrance_hall = "corridor"                         # a model's name -> the fused name
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use placekit_core::{Error, Result};
use placekit_eval::dataset::sequence::relative_path;
use placekit_temporal::{FrameWeighting, Transitions};
use serde::{Deserialize, Serialize};

use crate::config::read_config_text;

/// The VPC filter's p_stay = 0.99 at the laser's 10 Hz, as place changes per second:
/// -10 ln 0.99 = 0.1005.
pub const DEFAULT_SWITCH_RATE: f64 = 0.100_503_358_535_014_4;

fn default_switch_rate() -> f64 {
    DEFAULT_SWITCH_RATE
}

/// A fusion's settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FusionConfig {
    /// The models, in order (read from a file: relative to its folder).
    pub models: Vec<PathBuf>,
    /// One weight per model; empty: all 1 (the product of calibrated likelihoods).
    #[serde(default)]
    pub weights: Vec<f64>,
    /// Expected place changes per second (the transition model between messages).
    #[serde(default = "default_switch_rate")]
    pub switch_rate: f64,
    /// A model's class name (or a frame label) -> the fused class name.
    #[serde(default)]
    pub class_map: BTreeMap<String, String>,
    /// Transitions learned from training timelines (`eval --save-fusion
    /// --learn-transitions`), over the fused classes in order; absent: the sticky model of
    /// `switch_rate`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transitions: Option<Transitions>,
    /// Per model, how much of each of its frames' evidence counts: `uniform` (by default),
    /// or `entropy` (scaled by the frame's informativeness); empty: all uniform.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub frame_weighting: Vec<FrameWeighting>,
}

impl FusionConfig {
    /// Settings for `models` with weights 1, the default switch rate and no class map.
    pub fn new(models: Vec<PathBuf>) -> FusionConfig {
        FusionConfig {
            models,
            weights: Vec::new(),
            switch_rate: DEFAULT_SWITCH_RATE,
            class_map: BTreeMap::new(),
            transitions: None,
            frame_weighting: Vec::new(),
        }
    }

    /// The transition model over `classes` fused classes: the learned one (which must have
    /// as many), else the sticky model of the switch rate.
    pub fn transitions(&self, classes: usize) -> Result<Transitions> {
        match &self.transitions {
            Some(t) if t.classes() == classes => Ok(t.clone()),
            Some(t) => Err(Error::param(
                "fusion",
                format!(
                    "learned transitions over {} classes for a fusion of {classes}",
                    t.classes()
                ),
            )),
            None => Transitions::sticky(self.switch_rate, classes),
        }
    }

    /// The fusion of `models` (weights 1) with the class map of `pairs`, each
    /// `MODEL_CLASS=FUSED_CLASS` (the `--class-map` flag's values); or, with `file`, the
    /// fusion file (`--fusion`; then neither `models` nor `pairs` may be given).
    pub fn of_flags(
        file: Option<&Path>,
        models: &[PathBuf],
        pairs: &[String],
    ) -> Result<FusionConfig> {
        if let Some(p) = file {
            if !models.is_empty() || !pairs.is_empty() {
                return Err(Error::usage(
                    "--fusion names the models and the class map: give no --model or --class-map with it",
                ));
            }
            return FusionConfig::read(p);
        }
        let mut c = FusionConfig::new(models.to_vec());
        c.class_map
            .extend(placekit_core::name_pairs("class-map", pairs)?);
        c.check()?;
        Ok(c)
    }

    /// The weight of each model (1 each when none is given).
    pub fn weights(&self) -> Vec<f64> {
        if self.weights.is_empty() {
            vec![1.0; self.models.len()]
        } else {
            self.weights.clone()
        }
    }

    /// The class map as pairs.
    pub fn class_map(&self) -> Vec<(String, String)> {
        self.class_map
            .iter()
            .map(|(a, b)| (a.clone(), b.clone()))
            .collect()
    }

    /// Checks the counts and the numbers.
    pub fn check(&self) -> Result<()> {
        if self.models.is_empty() {
            return Err(Error::param("fusion", "no models"));
        }
        if !self.weights.is_empty() && self.weights.len() != self.models.len() {
            return Err(Error::param(
                "fusion",
                format!(
                    "{} weights for {} models",
                    self.weights.len(),
                    self.models.len()
                ),
            ));
        }
        if let Some(w) = self.weights.iter().find(|w| !(w.is_finite() && **w >= 0.0)) {
            return Err(Error::param(
                "fusion",
                format!("weight {w}: finite and >= 0"),
            ));
        }
        if self.frame_weighting.len() > self.models.len() {
            return Err(Error::param(
                "fusion",
                format!(
                    "{} frame weightings for {} models",
                    self.frame_weighting.len(),
                    self.models.len()
                ),
            ));
        }
        placekit_temporal::stay_probability(self.switch_rate, 0.0)?;
        self.transitions.as_ref().map_or(Ok(()), Transitions::check)
    }

    /// Reads a fusion file; its relative model paths are resolved against its folder. A bad
    /// key or value is an invalid-parameter error naming the file.
    pub fn read(path: &Path) -> Result<FusionConfig> {
        let text = read_config_text(path, "fusion")?;
        let named = |m: String| Error::param("fusion", format!("{}: {m}", path.display()));
        let mut c: FusionConfig =
            toml::from_str(&text).map_err(|e| named(e.to_string().trim_end().to_string()))?;
        c.check().map_err(|e| named(e.to_string()))?;
        let dir = path.parent().unwrap_or(Path::new(""));
        for m in &mut c.models {
            if m.is_relative() {
                *m = dir.join(&*m);
            }
        }
        Ok(c)
    }

    /// Writes the settings to `path` (atomically), model paths relative to its folder.
    pub fn write(&self, path: &Path) -> Result<()> {
        self.check()?;
        let dir = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let dir = std::fs::canonicalize(dir).map_err(|e| Error::io(dir, e))?;
        let mut out = self.clone();
        for m in &mut out.models {
            let abs = std::fs::canonicalize(&*m).map_err(|e| Error::io(&*m, e))?;
            *m = relative_path(&abs, &dir);
        }
        let text = toml::to_string(&out)
            .map_err(|e| Error::InvalidData(format!("cannot write TOML: {e}")))?;
        placekit_core::fsio::write_atomic(path, text.as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fusion_file_round_trips_with_paths_relative_to_it() {
        let dir = tempfile::tempdir().unwrap();
        let models = dir.path().join("models");
        std::fs::create_dir_all(&models).unwrap();
        for m in ["cam.placekit", "laser.placekit"] {
            std::fs::write(models.join(m), b"x").unwrap();
        }
        let mut c = FusionConfig::new(vec![
            models.join("cam.placekit"),
            models.join("laser.placekit"),
        ]);
        c.weights = vec![0.5, 1.25];
        c.class_map
            .insert("entrance_hall".into(), "corridor".into());
        c.frame_weighting = vec![FrameWeighting::Entropy, FrameWeighting::Uniform];
        c.transitions = Some(Transitions::sticky(0.2, 3).unwrap());
        let path = dir.path().join("fusion.toml");
        c.write(&path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("\"models/cam.placekit\""), "{text}");
        let back = FusionConfig::read(&path).unwrap();
        assert_eq!(back.weights, c.weights);
        assert_eq!(back.class_map, c.class_map);
        assert_eq!(back.frame_weighting, c.frame_weighting);
        assert_eq!(back.transitions, c.transitions);
        assert!(
            text.contains("frame_weighting = [\"entropy\", \"uniform\"]"),
            "{text}"
        );
        assert_eq!(back.switch_rate, DEFAULT_SWITCH_RATE);
        assert_eq!(
            std::fs::canonicalize(&back.models[1]).unwrap(),
            std::fs::canonicalize(models.join("laser.placekit")).unwrap()
        );
    }

    #[test]
    fn bad_fusion_files_are_named_errors() {
        let dir = tempfile::tempdir().unwrap();
        for (text, want) in [
            ("models = [\"a\"]\nweights = [nan]\n", "weight NaN"),
            (
                "models = [\"a\", \"b\"]\nweights = [1.0]\n",
                "1 weights for 2 models",
            ),
            ("models = []\n", "no models"),
            ("models = [\"a\"]\nswitch_rate = -1.0\n", "switch-rate"),
            ("models = [\"a\"]\nwieghts = [1.0]\n", "unknown field"),
            ("models = 3\n", "invalid type"),
            (
                "models = [\"a\"]\nframe_weighting = [\"entropy\", \"entropy\"]\n",
                "2 frame weightings for 1 models",
            ),
            (
                "models = [\"a\"]\nframe_weighting = [\"sharp\"]\n",
                "unknown variant",
            ),
        ] {
            let p = dir.path().join("f.toml");
            std::fs::write(&p, text).unwrap();
            let e = FusionConfig::read(&p).unwrap_err().to_string();
            assert!(e.contains("f.toml") && e.contains(want), "{text}: {e}");
        }
    }
}
