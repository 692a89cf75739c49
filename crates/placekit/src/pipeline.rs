//! The trained VPC pipeline (Wu, Christensen & Rehg, IROS 2009, Sec. IV) and its training.
//!
//! grey image -> spatial CENTRIST (Sobel, census, 4x4 sub-windows, 256 bins each)
//!            -> one k-means++ codebook per sub-window (K = 50): 16 codeword indices
//!            -> naive Bayes over the 16 codewords (Laplace, uniform prior): ln P(Z | X)
//!            -> Bayesian filter over time (p_e = 0.99), see [`crate::Stream`].
//!
//! Every stage is an enum of one variant today, so that later systems (GIST + SOM, CRFH +
//! SVM) extend the model file instead of replacing it. Training is deterministic for a given
//! seed whatever the thread count: descriptors are pure functions of the images, sub-window
//! codebooks are seeded by (seed, window index), sums run in a fixed order.

use placekit_core::{ClassSet, Error, GrayImage, Result};
use placekit_eval::dataset::ImageSet;
use placekit_learn::kmeans::{KMeans, KMeansParams};
use placekit_learn::naive_bayes::{CodewordNaiveBayes, NaiveBayesParams};
use placekit_temporal::BayesFilterParams;
use placekit_vision::centrist::{CentristExtractor, CentristParams, SpatialCentrist};
use placekit_vision::decode::ImageLoader;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::progress::Progress;
use crate::stream::Stream;

/// Everything training needs, with the paper's defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct TrainParams {
    /// How images are read (pixel limit, optional resize). By default, full size, 100 Mpixel limit.
    pub image: ImageLoader,
    /// CENTRIST settings. By default, Sobel on, 4x4 grid, 256 bins.
    pub centrist: CentristParams,
    /// Codebook settings (per sub-window). By default, K = 50, 100 iterations, seed 0.
    pub kmeans: KMeansParams,
    /// Classifier settings. By default, α = 1, uniform prior.
    pub naive_bayes: NaiveBayesParams,
    /// Temporal filter saved with the model. By default, the Bayesian filter with p_e = 0.99.
    pub temporal: TemporalModel,
}

/// The frame descriptor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Descriptor {
    /// Spatial CENTRIST (VPC Sec. IV-A).
    SpatialCentrist(CentristParams),
}

/// The codebooks turning a descriptor into codeword indices.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Quantizer {
    /// One k-means codebook per sub-window position (VPC Sec. IV-A).
    PerWindowKMeans(Vec<KMeans>),
}

/// The per-frame classifier.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Classifier {
    /// Naive Bayes over codewords (VPC Eq. 3).
    NaiveBayes(CodewordNaiveBayes),
}

/// How frames are integrated over time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum TemporalModel {
    /// Each frame on its own.
    None,
    /// The VPC Bayesian filter (Sec. IV-B).
    BayesFilter(BayesFilterParams),
}

impl Default for TemporalModel {
    fn default() -> Self {
        TemporalModel::BayesFilter(BayesFilterParams::default())
    }
}

/// What the model was trained on, for `describe-model` and reports.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// The placekit version that trained it.
    pub placekit_version: String,
    /// Codebook settings used.
    pub kmeans: KMeansParams,
    /// Classifier settings used.
    pub naive_bayes: NaiveBayesParams,
    /// Training images per class, in class order.
    pub images_per_class: Vec<usize>,
}

/// A trained place categorizer: descriptor, codebooks, classifier, class names, filter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Model {
    pub(crate) classes: ClassSet,
    pub(crate) image: ImageLoader,
    pub(crate) descriptor: Descriptor,
    pub(crate) quantizer: Quantizer,
    pub(crate) classifier: Classifier,
    pub(crate) temporal: TemporalModel,
    pub(crate) provenance: Provenance,
}

/// Reads and describes one image file with the given settings.
pub(crate) fn describe_file(
    loader: &ImageLoader,
    extractor: &mut CentristExtractor,
    path: &std::path::Path,
) -> Result<SpatialCentrist> {
    let img = loader.load_gray(path)?;
    extractor.describe(&img).map_err(|e| Error::Decode {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

impl Model {
    /// Trains on an image set read from disk (images are read and described in parallel).
    pub fn train_set(
        params: &TrainParams,
        set: &ImageSet,
        progress: &dyn Progress,
    ) -> Result<Model> {
        params.centrist.check()?;
        progress.stage("describing training images", set.items.len());
        let descriptors: Vec<SpatialCentrist> = set
            .items
            .par_iter()
            .map_init(
                || CentristExtractor::new(params.centrist.clone()),
                |ex, item| {
                    let ex = ex
                        .as_mut()
                        .map_err(|e| Error::param("grid", e.to_string()))?;
                    let d = describe_file(&params.image, ex, &item.path);
                    progress.advance(1);
                    d
                },
            )
            .collect::<Result<_>>()?;
        let labels: Vec<usize> = set.items.iter().map(|i| i.class).collect();
        Model::train_descriptors(params, set.classes.clone(), &descriptors, &labels, progress)
    }

    /// Trains on in-memory grey images with their class indices.
    pub fn train_images(
        params: &TrainParams,
        classes: ClassSet,
        images: &[(GrayImage, usize)],
        progress: &dyn Progress,
    ) -> Result<Model> {
        params.centrist.check()?;
        progress.stage("describing training images", images.len());
        let descriptors: Vec<SpatialCentrist> = images
            .par_iter()
            .map_init(
                || CentristExtractor::new(params.centrist.clone()),
                |ex, (img, _)| {
                    let ex = ex
                        .as_mut()
                        .map_err(|e| Error::param("grid", e.to_string()))?;
                    let d = ex.describe(img);
                    progress.advance(1);
                    d
                },
            )
            .collect::<Result<_>>()?;
        let labels: Vec<usize> = images.iter().map(|(_, c)| *c).collect();
        Model::train_descriptors(params, classes, &descriptors, &labels, progress)
    }

    /// Trains from descriptors already computed with `params.centrist`.
    pub fn train_descriptors(
        params: &TrainParams,
        classes: ClassSet,
        descriptors: &[SpatialCentrist],
        labels: &[usize],
        progress: &dyn Progress,
    ) -> Result<Model> {
        if descriptors.len() != labels.len() {
            return Err(Error::InvalidData(
                "one label per descriptor is needed".into(),
            ));
        }
        if let Some(&bad) = labels.iter().find(|&&l| l >= classes.len()) {
            return Err(Error::InvalidData(format!(
                "label {bad} outside {} classes",
                classes.len()
            )));
        }
        let mut images_per_class = vec![0usize; classes.len()];
        for &l in labels {
            images_per_class[l] += 1;
        }
        if let Some(c) = images_per_class.iter().position(|&n| n == 0) {
            return Err(Error::InvalidData(format!(
                "class `{}` has no training images",
                classes.name(c)
            )));
        }
        if let TemporalModel::BayesFilter(f) = &params.temporal {
            f.check()?;
        }
        let windows = params.centrist.windows();
        let bins = params.centrist.bins();
        if descriptors
            .iter()
            .any(|d| d.windows() != windows || d.bins() != bins)
        {
            return Err(Error::InvalidData(
                "descriptors were computed with other CENTRIST settings".into(),
            ));
        }
        if descriptors.len() < params.kmeans.k {
            return Err(Error::param(
                "k",
                format!(
                    "{} codewords per sub-window but only {} training images; use --k {} or fewer",
                    params.kmeans.k,
                    descriptors.len(),
                    descriptors.len()
                ),
            ));
        }
        progress.stage("clustering sub-window codebooks", windows);
        let codebooks: Vec<KMeans> = (0..windows)
            .into_par_iter()
            .map(|w| {
                let data: Vec<f32> = descriptors
                    .iter()
                    .flat_map(|d| d.window(w).iter().copied())
                    .collect();
                let p = KMeansParams {
                    seed: placekit_core::SplitMix64::derive(params.kmeans.seed, w as u64)
                        .next_u64(),
                    ..params.kmeans.clone()
                };
                let km = KMeans::fit(&p, &data, bins);
                progress.advance(1);
                km
            })
            .collect::<Result<_>>()?;
        let quantizer = Quantizer::PerWindowKMeans(codebooks);
        let words: Vec<u32> = descriptors
            .iter()
            .flat_map(|d| quantize(&quantizer, d))
            .collect();
        let codewords: Vec<usize> = match &quantizer {
            Quantizer::PerWindowKMeans(cb) => cb.iter().map(KMeans::k).collect(),
        };
        let nb =
            CodewordNaiveBayes::fit(&params.naive_bayes, &classes, &codewords, &words, labels)?;
        Ok(Model {
            classes,
            image: params.image.clone(),
            descriptor: Descriptor::SpatialCentrist(params.centrist.clone()),
            quantizer,
            classifier: Classifier::NaiveBayes(nb),
            temporal: params.temporal.clone(),
            provenance: Provenance {
                placekit_version: env!("CARGO_PKG_VERSION").to_string(),
                kmeans: params.kmeans.clone(),
                naive_bayes: params.naive_bayes.clone(),
                images_per_class,
            },
        })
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

    /// The temporal integration saved with the model.
    pub fn temporal(&self) -> &TemporalModel {
        &self.temporal
    }

    /// Replaces the temporal integration (e.g. another p_e, or none).
    pub fn set_temporal(&mut self, temporal: TemporalModel) -> Result<()> {
        if let TemporalModel::BayesFilter(f) = &temporal {
            f.check()?;
        }
        self.temporal = temporal;
        Ok(())
    }

    /// Training provenance.
    pub fn provenance(&self) -> &Provenance {
        &self.provenance
    }

    /// A fresh descriptor extractor for this model.
    pub fn extractor(&self) -> Result<CentristExtractor> {
        match &self.descriptor {
            Descriptor::SpatialCentrist(p) => CentristExtractor::new(p.clone()),
        }
    }

    /// Reads and describes an image file with this model's settings.
    pub fn describe_file(
        &self,
        extractor: &mut CentristExtractor,
        path: &std::path::Path,
    ) -> Result<SpatialCentrist> {
        describe_file(&self.image, extractor, path)
    }

    /// Codeword indices of a descriptor (one per sub-window).
    pub fn encode(&self, descriptor: &SpatialCentrist) -> Result<Vec<u32>> {
        let Descriptor::SpatialCentrist(p) = &self.descriptor;
        if descriptor.windows() != p.windows() || descriptor.bins() != p.bins() {
            return Err(Error::InvalidData(format!(
                "descriptor of {} windows x {} bins; the model expects {} x {}",
                descriptor.windows(),
                descriptor.bins(),
                p.windows(),
                p.bins()
            )));
        }
        Ok(quantize(&self.quantizer, descriptor))
    }

    /// ln P(Z | c) for every class, from codeword indices.
    pub fn log_likelihood(&self, words: &[u32], out: &mut [f64]) -> Result<()> {
        match &self.classifier {
            Classifier::NaiveBayes(nb) => nb.log_likelihood(words, out),
        }
    }

    /// ln P(c), the classifier's class prior.
    pub fn log_prior(&self) -> &[f64] {
        match &self.classifier {
            Classifier::NaiveBayes(nb) => nb.log_prior(),
        }
    }

    /// The normalised log-posterior ln P(c | Z) from the log-likelihoods (prior included).
    pub fn log_posterior(&self, log_likelihood: &[f64]) -> Vec<f64> {
        let mut post: Vec<f64> = log_likelihood
            .iter()
            .zip(self.log_prior())
            .map(|(l, p)| l + p)
            .collect();
        placekit_core::logspace::normalise_log(&mut post);
        post
    }

    /// ln P(Z | c) for every class, from a file.
    pub fn file_log_likelihood(
        &self,
        extractor: &mut CentristExtractor,
        path: &std::path::Path,
    ) -> Result<Vec<f64>> {
        let d = self.describe_file(extractor, path)?;
        let words = self.encode(&d)?;
        let mut ll = vec![0.0; self.classes.len()];
        self.log_likelihood(&words, &mut ll)?;
        Ok(ll)
    }

    /// A stream over frames with this model's temporal integration.
    pub fn stream(&self) -> Result<Stream<'_>> {
        Stream::new(self)
    }

    /// Checks internal consistency (used after loading a file).
    pub fn validate(&self) -> Result<()> {
        let Descriptor::SpatialCentrist(p) = &self.descriptor;
        p.check()?;
        let Quantizer::PerWindowKMeans(cb) = &self.quantizer;
        if cb.len() != p.windows() {
            return Err(Error::InvalidData(format!(
                "{} codebooks for {} sub-windows",
                cb.len(),
                p.windows()
            )));
        }
        if cb.iter().any(|k| k.dim() != p.bins() || k.k() == 0) {
            return Err(Error::InvalidData(
                "a codebook's dimension does not match the descriptor".into(),
            ));
        }
        let Classifier::NaiveBayes(nb) = &self.classifier;
        let expected: Vec<usize> = cb.iter().map(KMeans::k).collect();
        if nb.codewords() != expected.as_slice() || nb.classes() != self.classes.len() {
            return Err(Error::InvalidData(
                "the classifier does not match the codebooks or classes".into(),
            ));
        }
        if let TemporalModel::BayesFilter(f) = &self.temporal {
            f.check()?;
        }
        Ok(())
    }
}

fn quantize(q: &Quantizer, d: &SpatialCentrist) -> Vec<u32> {
    match q {
        Quantizer::PerWindowKMeans(cb) => cb
            .iter()
            .enumerate()
            .map(|(w, km)| km.nearest(d.window(w)).0 as u32)
            .collect(),
    }
}
