//! The interface every temporal integrator implements: fed one frame's per-class
//! log-likelihoods at a time, it answers a normalised log-belief over the classes.

/// A frame-by-frame integrator of per-class evidence.
pub trait TemporalIntegrator {
    /// Feeds one frame's log-likelihoods (one per class); returns the normalised log-belief.
    fn update(&mut self, log_likelihood: &[f64]) -> placekit_core::Result<&[f64]>;
    /// Forgets all evidence (back to the prior).
    fn reset(&mut self);
    /// The current normalised log-belief.
    fn log_belief(&self) -> &[f64];
}
