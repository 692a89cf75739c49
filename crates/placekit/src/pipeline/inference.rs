//! What a trained model says of one description: codewords, log-likelihoods, posteriors,
//! the classifier's own decision.

use placekit_core::{Error, Result};
use rayon::prelude::*;

use crate::describe::{Describer, Description};

use super::model::{Classifier, Model, Quantizer};

impl Model {
    /// A fresh describer for this model.
    pub fn describer(&self) -> Result<Describer> {
        Describer::new(&self.descriptor)
    }

    /// Codeword indices of a description (16 for spatial CENTRIST, 1 for a SOM; an error for
    /// an SVM model, which has no codewords).
    pub fn encode(&self, description: &Description) -> Result<Vec<u32>> {
        quantize(&self.quantizer, description)
    }

    /// ln P(Z | c) for every class, from codeword indices (naive Bayes models).
    pub fn log_likelihood(&self, words: &[u32], out: &mut [f64]) -> Result<()> {
        match &self.classifier {
            Classifier::NaiveBayes(nb) => nb.log_likelihood(words, out),
            Classifier::Svm(_) | Classifier::Boost(_) => Err(Error::InvalidData(
                "this model has no codewords: use description_log_likelihood".into(),
            )),
        }
    }

    /// ln P(c), the classifier's class prior (uniform for an SVM, whose coupled
    /// probabilities already carry the training set's class frequencies).
    pub fn log_prior(&self) -> std::borrow::Cow<'_, [f64]> {
        match &self.classifier {
            Classifier::NaiveBayes(nb) => nb.log_prior().into(),
            Classifier::Svm(s) => vec![-(s.classes() as f64).ln(); s.classes()].into(),
            Classifier::Boost(b) => vec![-(b.classes() as f64).ln(); b.classes()].into(),
        }
    }

    /// The normalised log-posterior ln P(c | Z) from the log-likelihoods (prior included).
    pub fn log_posterior(&self, log_likelihood: &[f64]) -> Vec<f64> {
        let mut post: Vec<f64> = log_likelihood
            .iter()
            .zip(self.log_prior().iter())
            .map(|(l, p)| l + p)
            .collect();
        placekit_core::logspace::normalise_log(&mut post);
        post
    }

    /// ln P(Z | c) for every class, of a description. For an SVM: the logarithms of its
    /// coupled class probabilities (floored at 1e-12), which the temporal integrators then
    /// treat as likelihoods under a uniform prior.
    pub fn description_log_likelihood(&self, description: &Description) -> Result<Vec<f64>> {
        let mut ll = vec![0.0; self.classes.len()];
        self.description_log_likelihood_into(description, &mut ll)?;
        Ok(ll)
    }

    /// [`Model::description_log_likelihood`] of many descriptions, in parallel. An SVM takes
    /// them in batches (its dense support vectors are then read once per tile of frames, not
    /// once per frame); the values are the per-frame ones.
    pub fn descriptions_log_likelihoods(
        &self,
        descriptions: &[Description],
    ) -> Result<Vec<Vec<f64>>> {
        match (&self.quantizer, &self.classifier) {
            (Quantizer::Features(fm), Classifier::Svm(svm)) => {
                let chunks: Vec<Vec<Vec<f64>>> = descriptions
                    .par_chunks(SVM_BATCH)
                    .map(|chunk| -> Result<Vec<Vec<f64>>> {
                        let x = fm.vectors(chunk)?;
                        let rows: Vec<_> = (0..x.len()).map(|i| x.row(i)).collect();
                        Ok(svm
                            .probabilities_batch(&rows)?
                            .into_iter()
                            .map(|p| {
                                let mut ll: Vec<f64> =
                                    p.into_iter().map(|p| p.max(1e-12).ln()).collect();
                                self.temper(&mut ll);
                                ll
                            })
                            .collect())
                    })
                    .collect::<Result<_>>()?;
                Ok(chunks.into_iter().flatten().collect())
            }
            _ => descriptions
                .par_iter()
                .map(|d| self.description_log_likelihood(d))
                .collect(),
        }
    }

    /// [`Model::description_log_likelihood`] into a buffer of one value per class.
    pub fn description_log_likelihood_into(
        &self,
        description: &Description,
        out: &mut [f64],
    ) -> Result<()> {
        self.untempered_log_likelihood_into(description, out)?;
        self.temper(out);
        Ok(())
    }

    /// The evidence divided by the model's temperature (nothing to do at 1).
    fn temper(&self, ll: &mut [f64]) {
        if self.temperature != 1.0 {
            let inverse = 1.0 / self.temperature;
            ll.iter_mut().for_each(|v| *v *= inverse);
        }
    }

    /// The classifier's own log-likelihoods, before the temperature.
    fn untempered_log_likelihood_into(
        &self,
        description: &Description,
        out: &mut [f64],
    ) -> Result<()> {
        match (&self.quantizer, &self.classifier) {
            (Quantizer::Features(fm), Classifier::Svm(svm)) => {
                let p = fm.with_vector(description, |v| svm.probabilities(v))??;
                out.iter_mut()
                    .zip(p)
                    .for_each(|(o, p)| *o = p.max(1e-12).ln());
                Ok(())
            }
            (Quantizer::Features(fm), Classifier::Boost(b)) => {
                let p = fm.with_vector(description, |v| b.probabilities(v.values()))??;
                out.iter_mut()
                    .zip(p)
                    .for_each(|(o, p)| *o = p.max(1e-12).ln());
                Ok(())
            }
            _ => {
                let words = self.encode(description)?;
                self.log_likelihood(&words, out)
            }
        }
    }

    /// The SVM's one-vs-one vote winner for a description (libsvm's prediction without
    /// probabilities), or `None` for a naive Bayes model.
    pub fn svm_vote(&self, description: &Description) -> Result<Option<usize>> {
        match (&self.quantizer, &self.classifier) {
            (Quantizer::Features(fm), Classifier::Svm(svm)) => {
                Ok(Some(fm.with_vector(description, |v| svm.predict(v))?))
            }
            _ => Ok(None),
        }
    }

    /// The frame classifier's own decision for a description: the SVM's one-vs-one vote, the
    /// boosted classifier's decision list or arg max of margins; `None` for naive Bayes (whose
    /// decision is the arg max of the posterior).
    pub fn classifier_decision(&self, description: &Description) -> Result<Option<usize>> {
        match (&self.quantizer, &self.classifier) {
            (Quantizer::Features(fm), Classifier::Boost(b)) => Ok(Some(
                fm.with_vector(description, |v| b.predict(v.values()))??,
            )),
            _ => self.svm_vote(description),
        }
    }

    /// The frame classifier's decision for a description: [`Model::classifier_decision`]
    /// where the classifier has its own, else the arg max of the posterior.
    pub fn decide(&self, description: &Description) -> Result<usize> {
        match self.classifier_decision(description)? {
            Some(c) => Ok(c),
            None => {
                let ll = self.description_log_likelihood(description)?;
                Ok(placekit_core::logspace::arg_max(&self.log_posterior(&ll)))
            }
        }
    }
}

pub(super) fn quantize(q: &Quantizer, d: &Description) -> Result<Vec<u32>> {
    match (q, d) {
        (Quantizer::PerWindowKMeans(cb), Description::Spatial(s)) => {
            if s.windows() != cb.len() || cb.first().is_some_and(|k| k.dim() != s.bins()) {
                return Err(Error::InvalidData(format!(
                    "descriptor of {} windows x {} bins does not fit the model's codebooks",
                    s.windows(),
                    s.bins()
                )));
            }
            Ok(cb
                .iter()
                .enumerate()
                .map(|(w, km)| km.nearest(s.window(w)).0 as u32)
                .collect())
        }
        (Quantizer::Som { pca, som }, Description::Global(v)) => {
            // Borrow the signature when there is no PCA: no copy per frame.
            let x: std::borrow::Cow<[f32]> = match pca {
                Some(p) => p.transform(v)?.into(),
                None => v.as_slice().into(),
            };
            if x.len() != som.dim() {
                return Err(Error::InvalidData(format!(
                    "signature of {} values; the SOM expects {}",
                    x.len(),
                    som.dim()
                )));
            }
            Ok(vec![som.bmu(&x).0 as u32])
        }
        (Quantizer::Features(_), _) => {
            Err(Error::InvalidData("an SVM model has no codewords".into()))
        }
        _ => Err(Error::InvalidData(
            "the description does not fit the model's codebook".into(),
        )),
    }
}
/// Frames per batch when an SVM classifies many descriptions (enough to fill a tile of
/// frames in its blocked kernels; small enough to keep both threads busy on short runs).
pub(super) const SVM_BATCH: usize = 32;
