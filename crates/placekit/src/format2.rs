//! Model files of format 2 (placekit from the SVMs of Pronobis et al. 2006 up to the power
//! normalisation of SVM features): the format-2 layout of the types that changed since, read
//! with postcard and converted to today's types. A format-2 model is today's model with no
//! power normalisation ([`FeatureSpec::power`] `None`), so it classifies exactly as before;
//! a linear SVM's support vectors, which format 2 stored beside its weights, are counted and
//! dropped ([`Svm::from_parts`]).
//!
//! Postcard is not self-describing: a field added to a nested type shifts every byte after
//! it, so the old layout is spelled out here, type by type, down to the ones that changed
//! (`FeatureSpec`, on both paths that reach it: the fitted feature map and the provenance;
//! `Svm`, which gained its support-vector count).

use placekit_core::ClassSet;
use placekit_learn::kmeans::{KMeans, KMeansParams};
use placekit_learn::naive_bayes::CodewordNaiveBayes;
use placekit_learn::pca::{Components, Pca};
use placekit_learn::som::{Som, SomParams};
use placekit_learn::svm::cross_validation::GridPoint;
use placekit_learn::svm::{Kernel, Machine, Svm, Vectors};
use placekit_vision::decode::ImageLoader;
use serde::Deserialize;

use crate::features::{FeatureMap, FeatureSpec};
use crate::pipeline::{
    Classifier, ClassifierSpec, CodebookSpec, Descriptor, Model, Provenance, Quantizer,
    TemporalModel,
};

/// [`Model`] as format 2 stored it.
#[derive(Deserialize)]
#[cfg_attr(test, derive(serde::Serialize))]
pub(crate) struct ModelV2 {
    classes: ClassSet,
    image: ImageLoader,
    descriptor: Descriptor,
    quantizer: QuantizerV2,
    classifier: ClassifierV2,
    temporal: TemporalModel,
    provenance: ProvenanceV2,
}

#[derive(Deserialize)]
#[cfg_attr(test, derive(serde::Serialize))]
enum QuantizerV2 {
    PerWindowKMeans(Vec<KMeans>),
    Som { pca: Option<Pca>, som: Som },
    Features(FeatureMapV2),
}

#[derive(Deserialize)]
#[cfg_attr(test, derive(serde::Serialize))]
enum ClassifierV2 {
    NaiveBayes(CodewordNaiveBayes),
    Svm(SvmV2),
}

/// [`Svm`] without its support-vector count.
#[derive(Deserialize)]
#[cfg_attr(test, derive(serde::Serialize))]
struct SvmV2 {
    classes: usize,
    kernel: Kernel,
    sv: Vectors,
    machines: Vec<Machine>,
}

#[derive(Deserialize)]
#[cfg_attr(test, derive(serde::Serialize))]
struct FeatureMapV2 {
    spec: FeatureSpecV2,
    blocks: usize,
    block_len: usize,
    pcas: Vec<Pca>,
    sparse_dim: usize,
    scaling: Vec<(f32, f32)>,
    #[serde(deserialize_with = "placekit_core::nesting::deserialize_nested")]
    parts: Vec<FeatureMapV2>,
    weights: Vec<f32>,
}

/// [`FeatureSpec`] without `power`.
#[derive(Deserialize)]
#[cfg_attr(test, derive(serde::Serialize))]
struct FeatureSpecV2 {
    block_pca: Option<usize>,
    standardise_input: bool,
    standardise: bool,
    scale: bool,
    #[serde(deserialize_with = "placekit_core::nesting::deserialize_nested")]
    parts: Vec<FeatureSpecV2>,
    part_weights: Vec<f32>,
}

#[derive(Deserialize)]
#[cfg_attr(test, derive(serde::Serialize))]
struct ProvenanceV2 {
    placekit_version: String,
    codebook: CodebookSpecV2,
    classifier: ClassifierSpec,
    images_per_class: Vec<usize>,
    grid: Vec<GridPoint>,
}

#[derive(Deserialize)]
#[cfg_attr(test, derive(serde::Serialize))]
enum CodebookSpecV2 {
    PerWindowKMeans(KMeansParams),
    Som {
        som: SomParams,
        pca: Option<Components>,
    },
    Features(FeatureSpecV2),
}

impl From<FeatureSpecV2> for FeatureSpec {
    fn from(s: FeatureSpecV2) -> Self {
        FeatureSpec {
            power: None,
            block_pca: s.block_pca,
            standardise_input: s.standardise_input,
            standardise: s.standardise,
            scale: s.scale,
            parts: s.parts.into_iter().map(FeatureSpec::from).collect(),
            part_weights: s.part_weights,
        }
    }
}

impl From<FeatureMapV2> for FeatureMap {
    fn from(m: FeatureMapV2) -> Self {
        FeatureMap {
            spec: m.spec.into(),
            blocks: m.blocks,
            block_len: m.block_len,
            pcas: m.pcas,
            sparse_dim: m.sparse_dim,
            scaling: m.scaling,
            parts: m.parts.into_iter().map(FeatureMap::from).collect(),
            weights: m.weights,
        }
    }
}

impl TryFrom<ModelV2> for Model {
    type Error = placekit_core::Error;

    fn try_from(m: ModelV2) -> placekit_core::Result<Self> {
        let p = m.provenance;
        Ok(Model {
            classes: m.classes,
            image: m.image,
            descriptor: m.descriptor,
            quantizer: match m.quantizer {
                QuantizerV2::PerWindowKMeans(k) => Quantizer::PerWindowKMeans(k),
                QuantizerV2::Som { pca, som } => Quantizer::Som { pca, som },
                QuantizerV2::Features(f) => Quantizer::Features(f.into()),
            },
            classifier: match m.classifier {
                ClassifierV2::NaiveBayes(nb) => Classifier::NaiveBayes(nb),
                ClassifierV2::Svm(s) => {
                    Classifier::Svm(Svm::from_parts(s.classes, s.kernel, s.sv, s.machines)?)
                }
            },
            temporal: m.temporal,
            provenance: Provenance {
                placekit_version: p.placekit_version,
                codebook: match p.codebook {
                    CodebookSpecV2::PerWindowKMeans(k) => CodebookSpec::PerWindowKMeans(k),
                    CodebookSpecV2::Som { som, pca } => CodebookSpec::Som { som, pca },
                    CodebookSpecV2::Features(f) => CodebookSpec::Features(f.into()),
                },
                classifier: p.classifier,
                images_per_class: p.images_per_class,
                grid: p.grid,
                config: None,
            },
            temperature: 1.0,
        })
    }
}

/// Test support: today's model in the format-2 layout (`None` if it uses power
/// normalisation, which format 2 cannot hold), to check that old files still load.
#[cfg(test)]
pub(crate) fn downgrade(m: &Model) -> Option<ModelV2> {
    fn spec(s: &FeatureSpec) -> Option<FeatureSpecV2> {
        if s.power.is_some() {
            return None;
        }
        Some(FeatureSpecV2 {
            block_pca: s.block_pca,
            standardise_input: s.standardise_input,
            standardise: s.standardise,
            scale: s.scale,
            parts: s.parts.iter().map(spec).collect::<Option<_>>()?,
            part_weights: s.part_weights.clone(),
        })
    }
    fn map(f: &FeatureMap) -> Option<FeatureMapV2> {
        Some(FeatureMapV2 {
            spec: spec(&f.spec)?,
            blocks: f.blocks,
            block_len: f.block_len,
            pcas: f.pcas.clone(),
            sparse_dim: f.sparse_dim,
            scaling: f.scaling.clone(),
            parts: f.parts.iter().map(map).collect::<Option<_>>()?,
            weights: f.weights.clone(),
        })
    }
    let p = &m.provenance;
    Some(ModelV2 {
        classes: m.classes.clone(),
        image: m.image.clone(),
        descriptor: m.descriptor.clone(),
        quantizer: match &m.quantizer {
            Quantizer::PerWindowKMeans(k) => QuantizerV2::PerWindowKMeans(k.clone()),
            Quantizer::Som { pca, som } => QuantizerV2::Som {
                pca: pca.clone(),
                som: som.clone(),
            },
            Quantizer::Features(f) => QuantizerV2::Features(map(f)?),
        },
        classifier: match &m.classifier {
            Classifier::NaiveBayes(nb) => ClassifierV2::NaiveBayes(nb.clone()),
            Classifier::Svm(s) => ClassifierV2::Svm(SvmV2 {
                classes: s.classes(),
                kernel: s.kernel(),
                sv: s.stored_support_vectors().clone(),
                machines: s.machines().to_vec(),
            }),
            Classifier::Boost(_) => return None,
        },
        temporal: m.temporal.clone(),
        provenance: ProvenanceV2 {
            placekit_version: p.placekit_version.clone(),
            codebook: match &p.codebook {
                CodebookSpec::PerWindowKMeans(k) => CodebookSpecV2::PerWindowKMeans(k.clone()),
                CodebookSpec::Som { som, pca } => CodebookSpecV2::Som {
                    som: som.clone(),
                    pca: *pca,
                },
                CodebookSpec::Features(f) => CodebookSpecV2::Features(spec(f)?),
            },
            classifier: p.classifier.clone(),
            images_per_class: p.images_per_class.clone(),
            grid: p.grid.clone(),
        },
    })
}
