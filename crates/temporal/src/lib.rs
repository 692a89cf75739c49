//! # placekit-temporal
//!
//! Integration of per-frame place evidence over time. Every integrator implements
//! [`TemporalIntegrator`]: it is fed, frame by frame, the per-class observation
//! log-likelihoods ln P(Z_t | X_t = c) of any frame classifier and answers, at every frame, a
//! normalised log-belief over the classes. [`BayesFilter`] is the VPC system's recursive
//! Bayesian filter (Wu et al. 2009, Sec. IV-B, Eq. 4-6). Offline, a whole run is smoothed over
//! the same transitions: [`forward_backward`] marginals and [`viterbi`]'s path. Several
//! sensors feed one belief, each message at its own time stamp, through [`FusionFilter`].
#![deny(missing_docs)]

mod bayes_filter;
mod fusion_filter;
mod integrator;
mod smoothing;
mod transitions;
mod window;

pub use bayes_filter::{stay_probability, BayesFilter, BayesFilterParams};
pub use fusion_filter::{informativeness, FrameWeighting, FusedStep, FusionFilter};
pub use integrator::TemporalIntegrator;
pub use smoothing::{forward_backward, forward_backward_timed, viterbi, viterbi_timed};
pub use transitions::Transitions;
pub use window::{ChangePointParams, ResetMode, WindowIntegrator, WindowParams};
