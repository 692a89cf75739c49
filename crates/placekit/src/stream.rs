//! A trained model run over a stream of frames: per-frame evidence from the classifier and
//! the temporal integrator's belief on top (VPC Sec. IV-B: "a frame t is then classified as
//! arg max P(X_t | Z_1:t); when Bayesian filtering is not used, we use Eq. 3"; TBoW Eq. 4).

use std::ops::Deref;
use std::sync::Arc;

use placekit_core::logspace::arg_max;
use placekit_core::{GrayImage, Result};
use placekit_temporal::{BayesFilter, TemporalIntegrator, WindowIntegrator};

use crate::describe::Describer;
use crate::pipeline::{Model, TemporalModel};

/// The answer for one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameOutput {
    /// The frame classifier's decision (no temporal integration).
    pub predicted: usize,
    /// Its normalised log-posterior per class.
    pub log_posterior: Vec<f64>,
    /// The temporally integrated decision (equal to `predicted` without integration).
    pub filtered: usize,
    /// The integrator's normalised log-belief per class.
    pub filtered_log_posterior: Vec<f64>,
}

impl FrameOutput {
    /// The frame classifier's posterior per class (`log_posterior` exponentiated).
    pub fn posterior(&self) -> Vec<f64> {
        self.log_posterior.iter().map(|l| l.exp()).collect()
    }

    /// The integrator's belief per class (`filtered_log_posterior` exponentiated).
    pub fn filtered_posterior(&self) -> Vec<f64> {
        self.filtered_log_posterior
            .iter()
            .map(|l| l.exp())
            .collect()
    }
}

/// A run's timeline bars for [`placekit_eval::plot::timeline`]: the ground truth (when
/// known), then the filtered and the unfiltered decisions.
pub fn timeline_tracks(
    truth: Option<&[Option<usize>]>,
    outputs: &[FrameOutput],
) -> Vec<placekit_eval::plot::Track> {
    use placekit_eval::plot::Track;
    let mut t = Vec::new();
    if let Some(truth) = truth {
        t.push(Track {
            name: "ground truth".into(),
            labels: truth.to_vec(),
        });
    }
    t.push(Track {
        name: "filtered".into(),
        labels: outputs.iter().map(|o| Some(o.filtered)).collect(),
    });
    t.push(Track {
        name: "unfiltered".into(),
        labels: outputs.iter().map(|o| Some(o.predicted)).collect(),
    });
    t
}

/// A model running over a sequence of frames: `Stream<&Model>` from [`Model::stream`], or
/// `Stream<Arc<Model>>` from [`Stream::shared`] for callers that cannot hold a borrow (the
/// Python binding).
pub struct Stream<M: Deref<Target = Model>> {
    model: M,
    describer: Describer,
    ll: Vec<f64>,
    integrator: Option<Box<dyn TemporalIntegrator + Send>>,
}

/// The integrator a temporal model asks for.
pub(crate) fn integrator(model: &Model) -> Result<Option<Box<dyn TemporalIntegrator + Send>>> {
    let n = model.classes.len();
    Ok(match &model.temporal {
        TemporalModel::None => None,
        TemporalModel::BayesFilter(p) => Some(Box::new(BayesFilter::new(p, n)?)),
        TemporalModel::Window(p) => Some(Box::new(WindowIntegrator::new(p, n)?)),
    })
}

impl Model {
    /// A stream over frames with this model's temporal integration.
    pub fn stream(&self) -> Result<Stream<&Model>> {
        Stream::new(self)
    }
}

impl Stream<Arc<Model>> {
    /// A stream that shares ownership of its model.
    pub fn shared(model: Arc<Model>) -> Result<Self> {
        Stream::new(model)
    }
}

impl<M: Deref<Target = Model>> Stream<M> {
    pub(crate) fn new(model: M) -> Result<Self> {
        Ok(Stream {
            describer: model.describer()?,
            ll: vec![0.0; model.classes.len()],
            integrator: integrator(&model)?,
            model,
        })
    }

    /// Processes one grey frame.
    pub fn push(&mut self, frame: &GrayImage) -> Result<FrameOutput> {
        let d = self.describer.describe_gray(frame)?;
        self.model
            .description_log_likelihood_into(&d, &mut self.ll)?;
        integrate(&self.model, &mut self.integrator, &self.ll)
    }

    /// Processes one laser scan (a laser model; the scan's beams must match the training
    /// scans').
    pub fn push_scan(&mut self, scan: &placekit_laser::Scan) -> Result<FrameOutput> {
        let d = self.describer.describe_scan(scan)?;
        self.model
            .description_log_likelihood_into(&d, &mut self.ll)?;
        integrate(&self.model, &mut self.integrator, &self.ll)
    }

    /// Processes one frame of either sense (an image file is read with the model's loader).
    pub fn push_frame(&mut self, frame: crate::describe::Frame<'_>) -> Result<FrameOutput> {
        let d = self
            .describer
            .describe_frame(self.model.image_loader(), frame)?;
        self.model
            .description_log_likelihood_into(&d, &mut self.ll)?;
        integrate(&self.model, &mut self.integrator, &self.ll)
    }

    /// Processes one decoded sensor message of a ROS 2 bag (an image or a scan).
    pub fn push_sensor(&mut self, frame: &placekit_ros2::SensorFrame) -> Result<FrameOutput> {
        self.push_frame(match &frame.data {
            placekit_ros2::SensorData::Image(d) => crate::describe::Frame::Decoded(d),
            placekit_ros2::SensorData::Scan(s) => crate::describe::Frame::Scan(s),
        })
    }

    /// Processes one frame given its classifier log-likelihoods ln P(Z_t | c) (for callers
    /// that cache evidence, e.g. tours that revisit the same image).
    pub fn push_log_likelihood(&mut self, ll: &[f64]) -> Result<FrameOutput> {
        integrate(&self.model, &mut self.integrator, ll)
    }

    /// Forgets the temporal evidence (a new recording, a known room change).
    pub fn reset(&mut self) {
        if let Some(f) = &mut self.integrator {
            f.reset();
        }
    }
}

fn integrate(
    model: &Model,
    integrator: &mut Option<Box<dyn TemporalIntegrator + Send>>,
    ll: &[f64],
) -> Result<FrameOutput> {
    let post = model.log_posterior(ll);
    let predicted = arg_max(&post);
    let (filtered, filtered_log_posterior) = match integrator {
        Some(f) => {
            let b = f.update(ll)?.to_vec();
            (arg_max(&b), b)
        }
        None => (predicted, post.clone()),
    };
    Ok(FrameOutput {
        predicted,
        log_posterior: post,
        filtered,
        filtered_log_posterior,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timeline_tracks_are_the_truth_then_filtered_then_unfiltered() {
        let out = |predicted, filtered| FrameOutput {
            predicted,
            log_posterior: vec![0.0; 3],
            filtered,
            filtered_log_posterior: vec![0.0; 3],
        };
        let outputs = [out(0, 1), out(2, 1)];
        let t = timeline_tracks(Some(&[Some(1), None]), &outputs);
        let names: Vec<&str> = t.iter().map(|t| t.name.as_str()).collect();
        assert_eq!(names, ["ground truth", "filtered", "unfiltered"]);
        assert_eq!(t[0].labels, [Some(1), None]);
        assert_eq!(t[1].labels, [Some(1), Some(1)]);
        assert_eq!(t[2].labels, [Some(0), Some(2)]);
        assert_eq!(timeline_tracks(None, &outputs).len(), 2);
    }
}
