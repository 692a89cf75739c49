//! Fusion online: frames of several models' senses, one at a time in arrival order, each
//! described by its model and fed, at its time stamp, to one [`FusionFilter`] over the fused
//! classes (what `classify --fusion --bag` and Python's fused stream run).

use std::sync::Arc;

use placekit_core::logspace::{arg_max, normalise_log};
use placekit_core::{ClassSet, Error, Result};
use placekit_temporal::{FrameWeighting, FusionFilter, Transitions};

use super::{FusedClasses, FusionConfig};
use crate::describe::{Frame, Sense};
use crate::pipeline::{Describer, Model};
use crate::stream::FrameOutput;

/// Several models fused frame by frame.
pub struct FusedStream {
    models: Vec<Arc<Model>>,
    describers: Vec<Describer>,
    fused: FusedClasses,
    filter: FusionFilter,
    ll: Vec<f64>,
}

impl FusedStream {
    /// The fusion a [`FusionConfig`] describes: its models loaded, its classes, weights and
    /// transitions.
    pub fn from_config(config: &FusionConfig) -> Result<FusedStream> {
        config.check()?;
        let models = config
            .models
            .iter()
            .map(|p| crate::model_file::load_for_inference(p).map(Arc::new))
            .collect::<Result<Vec<_>>>()?;
        let refs: Vec<&Model> = models.iter().map(|m| m.as_ref()).collect();
        let fused = FusedClasses::new(&refs, &config.class_map())?;
        let transitions = config.transitions(fused.classes.len())?;
        Ok(
            FusedStream::new(models, fused, &config.weights(), transitions)?
                .with_weighting(&config.frame_weighting),
        )
    }

    /// The stream with each model's frames counted as its `weighting` says.
    pub fn with_weighting(mut self, weighting: &[FrameWeighting]) -> Self {
        self.filter = self.filter.with_weighting(weighting);
        self
    }

    /// A stream over `models` (in the order of `fused`'s columns and of `weights`).
    pub fn new(
        models: Vec<Arc<Model>>,
        fused: FusedClasses,
        weights: &[f64],
        transitions: Transitions,
    ) -> Result<Self> {
        if models.len() != fused.columns.len()
            || models.len() != weights.len()
            || transitions.classes() != fused.classes.len()
        {
            return Err(Error::InvalidData(format!(
                "{} models, {} class columns, {} weights and transitions over {} classes for {} fused classes",
                models.len(),
                fused.columns.len(),
                weights.len(),
                transitions.classes(),
                fused.classes.len()
            )));
        }
        Ok(FusedStream {
            describers: models
                .iter()
                .map(|m| m.describer())
                .collect::<Result<_>>()?,
            filter: FusionFilter::with_transitions(weights.to_vec(), transitions)?,
            models,
            ll: Vec::new(),
            fused,
        })
    }

    /// The fused classes.
    pub fn classes(&self) -> &ClassSet {
        &self.fused.classes
    }

    /// Model `k`.
    pub fn model(&self, k: usize) -> Option<&Model> {
        self.models.get(k).map(|m| m.as_ref())
    }

    /// The sense of model `k`'s frames.
    pub fn sense(&self, k: usize) -> Option<Sense> {
        self.models.get(k).map(|m| m.descriptor().sense())
    }

    /// The number of models.
    pub fn models(&self) -> usize {
        self.models.len()
    }

    /// The image loader of the first camera model (the default without one).
    pub fn image_loader(&self) -> placekit_vision::decode::ImageLoader {
        self.models
            .iter()
            .find(|m| m.descriptor().sense() == Sense::Camera)
            .map(|m| m.image_loader().clone())
            .unwrap_or_default()
    }

    /// Forgets everything (a new run).
    pub fn reset(&mut self) {
        self.filter.reset();
    }

    /// Model `k`'s frame at `time` seconds: described by that model, fused. The answer is over
    /// the fused classes: `predicted` from every model's latest frame, `filtered` the fused
    /// belief.
    pub fn push_frame(&mut self, k: usize, time: f64, frame: Frame<'_>) -> Result<FrameOutput> {
        let model = Arc::clone(
            self.models
                .get(k)
                .ok_or_else(|| Error::InvalidData(format!("no model {k} in the fusion")))?,
        );
        let d = self.describers[k].describe_frame(model.image_loader(), frame)?;
        let mut ll = std::mem::take(&mut self.ll);
        ll.resize(model.classes().len(), 0.0);
        let answer = model
            .description_log_likelihood_into(&d, &mut ll)
            .and_then(|()| self.push_log_likelihood(k, time, &ll));
        self.ll = ll;
        answer
    }

    /// Model `k`'s evidence ln P(Z | c) / T over its own classes, at `time` seconds.
    pub fn push_log_likelihood(&mut self, k: usize, time: f64, ll: &[f64]) -> Result<FrameOutput> {
        let columns = self
            .fused
            .columns
            .get(k)
            .ok_or_else(|| Error::InvalidData(format!("no model {k} in the fusion")))?;
        if ll.len() != self.models[k].classes().len() {
            return Err(Error::InvalidData(format!(
                "model {k} has {} classes, fed {} likelihoods",
                self.models[k].classes().len(),
                ll.len()
            )));
        }
        let mapped: Vec<f64> = columns.iter().map(|&c| ll[c]).collect();
        let step = self.filter.push(k, time, &mapped)?;
        let mut latest = self.filter.latest_sum();
        normalise_log(&mut latest);
        let belief = self.filter.log_belief().to_vec();
        Ok(FrameOutput {
            predicted: step.per_frame,
            log_posterior: latest,
            filtered: arg_max(&belief),
            filtered_log_posterior: belief,
        })
    }
}
