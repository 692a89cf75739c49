//! A trained model's data: its codebook ([`Quantizer`]), classifier, temporal integration and
//! provenance, the accessors, and the consistency check run after a model file is read.

use placekit_core::{ClassSet, Error, Result};
use placekit_learn::adaboost::Boosted;
use placekit_learn::kmeans::KMeans;
use placekit_learn::naive_bayes::CodewordNaiveBayes;
use placekit_learn::pca::Pca;
use placekit_learn::som::Som;
use placekit_learn::svm::cross_validation::GridPoint;
use placekit_learn::svm::Svm;

use placekit_vision::decode::ImageLoader;
use serde::{Deserialize, Serialize};

use crate::describe::Descriptor;
use crate::features::FeatureMap;

use super::params::{ClassifierSpec, CodebookSpec, TemporalModel};

/// The trained codebooks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Quantizer {
    /// One k-means codebook per sub-window position (VPC Sec. IV-A).
    PerWindowKMeans(Vec<KMeans>),
    /// PCA (optional) then a SOM; the word is the best-matching unit (TBoW Sec. 3.2).
    Som {
        /// The projection, if any.
        pca: Option<Pca>,
        /// The map.
        som: Som,
    },
    /// No codewords: the feature vector an SVM reads.
    Features(FeatureMap),
}

/// The per-frame classifier.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Classifier {
    /// Naive Bayes over codewords (VPC Eq. 3; TBoW Eq. 2 with one word per frame).
    NaiveBayes(CodewordNaiveBayes),
    /// A one-vs-one SVM with probability outputs (Pronobis et al. 2006).
    Svm(Svm),
    /// Boosted decision stumps with calibrated probabilities (Mozos et al. 2005).
    Boost(Boosted),
}

/// What the model was trained on, for `describe-model` and reports.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// The placekit version that trained it.
    pub placekit_version: String,
    /// Codebook settings used.
    pub codebook: CodebookSpec,
    /// Classifier settings used (for an SVM, with the C and γ chosen).
    pub classifier: ClassifierSpec,
    /// Training images per class, in class order.
    pub images_per_class: Vec<usize>,
    /// The cross-validated accuracy at each grid point, when C and γ were searched.
    pub grid: Vec<GridPoint>,
    /// The training configuration as a TOML document (the `TrainConfig` of `config`), when
    /// the trainer recorded one (`placekit train` does; models of format 4 and older have
    /// none). `placekit describe-model --config` prints it, so the run can be repeated.
    pub config: Option<String>,
}

/// A trained place model: descriptor, codebooks, classifier, class names, temporal settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self")]
pub struct Model {
    pub(crate) classes: ClassSet,
    pub(crate) image: ImageLoader,
    pub(crate) descriptor: Descriptor,
    pub(crate) quantizer: Quantizer,
    pub(crate) classifier: Classifier,
    pub(crate) temporal: TemporalModel,
    pub(crate) provenance: Provenance,
    /// The evidence's temperature T: every log-likelihood is divided by it before any
    /// integrator (or posterior) reads it; 1 leaves the classifier's own (and is left out of
    /// model files, so that their bytes stay those written before it existed).
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub(crate) temperature: f64,
}

fn one() -> f64 {
    1.0
}

fn is_one(t: &f64) -> bool {
    *t == 1.0
}

placekit_core::postcard_layout!(Model { classes: ClassSet, image: ImageLoader, descriptor: Descriptor,
    quantizer: Quantizer, classifier: Classifier, temporal: TemporalModel, provenance: Provenance }
    since { temperature: 1.0 });

impl Model {
    /// Builds what prediction derives from the model (an SVM's inverted index of sparse
    /// support vectors) now rather than at the first frame; the answers are the same.
    /// [`crate::model_file::load_for_inference`] does it while the file's checksum is checked.
    pub fn prepare(&self) {
        if let Classifier::Svm(svm) = &self.classifier {
            svm.prepare();
        }
    }

    /// The class names, in the order of all per-class outputs.
    pub fn classes(&self) -> &ClassSet {
        &self.classes
    }

    /// How this model reads images.
    pub fn image_loader(&self) -> &ImageLoader {
        &self.image
    }

    /// Replaces the image loader (e.g. a different pixel limit on a robot).
    pub fn set_image_loader(&mut self, loader: ImageLoader) {
        self.image = loader;
    }

    /// The descriptor settings.
    pub fn descriptor(&self) -> &Descriptor {
        &self.descriptor
    }

    /// The codebooks.
    pub fn quantizer(&self) -> &Quantizer {
        &self.quantizer
    }

    /// The frame classifier.
    pub fn classifier(&self) -> &Classifier {
        &self.classifier
    }

    /// The evidence's temperature (1: the classifier's own log-likelihoods).
    pub fn temperature(&self) -> f64 {
        self.temperature
    }

    /// Sets the evidence's temperature (finite and positive; 1: the classifier's own).
    pub fn set_temperature(&mut self, temperature: f64) -> Result<()> {
        if !(temperature.is_finite() && temperature > 0.0) {
            return Err(Error::param(
                "temperature",
                format!("{temperature} (must be finite and positive)"),
            ));
        }
        self.temperature = temperature;
        Ok(())
    }

    /// The temporal integration saved with the model.
    pub fn temporal(&self) -> &TemporalModel {
        &self.temporal
    }

    /// Replaces the temporal integration (another p_e, a window, none).
    pub fn set_temporal(&mut self, temporal: TemporalModel) -> Result<()> {
        temporal.check()?;
        self.temporal = temporal;
        Ok(())
    }

    /// Training provenance.
    pub fn provenance(&self) -> &Provenance {
        &self.provenance
    }
    /// Checks internal consistency (used after loading a file).
    pub fn validate(&self) -> Result<()> {
        if !(self.temperature.is_finite() && self.temperature > 0.0) {
            return Err(Error::InvalidData(format!(
                "the evidence temperature is {} (it must be finite and positive)",
                self.temperature
            )));
        }
        self.descriptor.check()?;
        self.temporal.check()?;
        match (&self.descriptor, &self.quantizer) {
            (
                d @ (Descriptor::SpatialCentrist(_) | Descriptor::SpatialSift(_)),
                Quantizer::PerWindowKMeans(cb),
            ) => {
                let (windows, bins) = d.blocks();
                cb.iter().try_for_each(KMeans::validate)?;
                if cb.len() != windows || cb.iter().any(|k| k.dim() != bins || k.k() == 0) {
                    return Err(Error::InvalidData(
                        "the codebooks do not match the descriptor".into(),
                    ));
                }
            }
            (
                d @ (Descriptor::GlobalCentrist(_) | Descriptor::Gist(_)),
                Quantizer::Som { pca, som },
            ) => {
                let len = d.len();
                som.validate()?;
                if let Some(p) = pca {
                    p.validate()?;
                }
                let into_som = match pca {
                    Some(p) if p.dim() != len => {
                        return Err(Error::InvalidData(
                            "the PCA does not match the descriptor".into(),
                        ))
                    }
                    Some(p) => p.k(),
                    None => len,
                };
                if som.dim() != into_som {
                    return Err(Error::InvalidData(
                        "the SOM does not match the descriptor".into(),
                    ));
                }
            }
            (d, Quantizer::Features(fm)) => {
                fm.validate(d)?;
                if fm.input_len() != d.len() || fm.is_sparse() != d.is_sparse() {
                    return Err(Error::InvalidData(
                        "the feature map does not match the descriptor".into(),
                    ));
                }
            }
            _ => {
                return Err(Error::InvalidData(
                    "the codebook does not fit the descriptor".into(),
                ))
            }
        }
        match (&self.classifier, &self.quantizer) {
            (Classifier::NaiveBayes(nb), q) if !matches!(q, Quantizer::Features(_)) => {
                nb.validate()?;
                if nb.codewords() != codewords(q).as_slice() || nb.classes() != self.classes.len() {
                    return Err(Error::InvalidData(
                        "the classifier does not match the codebooks or classes".into(),
                    ));
                }
            }
            (Classifier::Boost(b), Quantizer::Features(fm)) => {
                b.validate()?;
                if b.classes() != self.classes.len() || b.dim() != fm.dim() || fm.is_sparse() {
                    return Err(Error::InvalidData(
                        "the boosted classifier does not match the features or classes".into(),
                    ));
                }
            }
            (Classifier::Svm(svm), Quantizer::Features(fm)) => {
                svm.validate()?;
                if svm.classes() != self.classes.len()
                    || svm.dim() != fm.dim()
                    || !svm.has_probabilities()
                {
                    return Err(Error::InvalidData(
                        "the SVM does not match the features or classes".into(),
                    ));
                }
            }
            _ => {
                return Err(Error::InvalidData(
                    "the classifier does not fit the codebook".into(),
                ))
            }
        }
        Ok(())
    }
}

pub(super) fn codewords(q: &Quantizer) -> Vec<usize> {
    match q {
        Quantizer::PerWindowKMeans(cb) => cb.iter().map(KMeans::k).collect(),
        Quantizer::Som { som, .. } => vec![som.units()],
        Quantizer::Features(_) => Vec::new(),
    }
}
