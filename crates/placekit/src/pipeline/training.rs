//! Training a model: images, scans or descriptions in, the codebook (per-window k-means++, a
//! SOM, or a feature map), the classifier (naive Bayes, SVM with its grid search, boosted
//! stumps) and the provenance out. Deterministic for a given seed whatever the thread count.

use placekit_core::{ClassSet, Error, GrayImage, Result, SplitMix64};
use placekit_eval::dataset::ImageSet;
use placekit_laser::Scan;
use placekit_learn::adaboost::{BoostParams, Boosted};
use placekit_learn::kmeans::{KMeans, KMeansParams};
use placekit_learn::naive_bayes::CodewordNaiveBayes;
use placekit_learn::pca::{Components, Pca};
use placekit_learn::som::{Som, SomParams};
use placekit_learn::svm::cross_validation::{choose, grid_search_prepared, Folds, GridPoint};
use placekit_learn::svm::kernel::MAX_SUM_PARTS;
use placekit_learn::svm::{Kernel, PartKernel, SumPart, Svm, VectorRef, Vectors};
use rayon::prelude::*;

use crate::describe::{Describer, Description};
use crate::features::{FeatureMap, FeatureSpec};
use crate::progress::Progress;

use super::batch::{describe_files_as, describe_files_each, describe_scans};
use super::inference::quantize;
use super::model::{codewords, Classifier, Model, Provenance, Quantizer};
use super::params::{params_for_scans, ClassifierSpec, Route, SvmSpec, TrainParams};

/// The mean of `distance` over up to 2 000 seeded pairs of distinct training vectors
/// (`None` when it has no value or is 0).
pub(super) fn mean_distance(
    x: &Vectors,
    seed: u64,
    distance: impl Fn(VectorRef, VectorRef) -> Option<f64>,
) -> Option<f64> {
    let n = x.len();
    if n < 2 {
        return None;
    }
    let mut g = SplitMix64::new(seed);
    let pairs = 2000.min(n * (n - 1) / 2);
    let mut sum = 0.0;
    for _ in 0..pairs {
        let a = g.below(n);
        let b = (a + 1 + g.below(n - 1)) % n;
        sum += distance(x.row(a), x.row(b))?;
    }
    Some(sum / pairs as f64).filter(|d| *d > 0.0)
}

impl Model {
    /// Trains on an image set read from disk (images are read and described in parallel).
    pub fn train_set(
        params: &TrainParams,
        set: &ImageSet,
        progress: &dyn Progress,
    ) -> Result<Model> {
        Model::train_set_inner(params, set, false, progress).map(|(m, _)| m)
    }

    /// [`Model::train_set`] that skips the images it cannot read (a damaged JPEG, a missing
    /// file) instead of failing, and returns their errors beside the model. A class left
    /// without images is still an error.
    pub fn train_set_skipping_unreadable(
        params: &TrainParams,
        set: &ImageSet,
        progress: &dyn Progress,
    ) -> Result<(Model, Vec<Error>)> {
        Model::train_set_inner(params, set, true, progress)
    }

    fn train_set_inner(
        params: &TrainParams,
        set: &ImageSet,
        skip_unreadable: bool,
        progress: &dyn Progress,
    ) -> Result<(Model, Vec<Error>)> {
        params.check()?;
        progress.stage("describing training images", set.items.len());
        let all: Vec<&std::path::Path> = set.items.iter().map(|i| i.path.as_path()).collect();
        let mut skipped = Vec::new();
        let mut paths = Vec::with_capacity(all.len());
        let mut descriptions = Vec::with_capacity(all.len());
        let mut labels = Vec::with_capacity(all.len());
        let described =
            describe_files_each(&params.descriptor, &params.image, &all, false, progress)?;
        for ((d, item), path) in described.into_iter().zip(&set.items).zip(&all) {
            match d {
                Ok(d) => {
                    descriptions.push(d);
                    labels.push(item.class);
                    paths.push(*path);
                }
                Err(e) if skip_unreadable => skipped.push(e),
                Err(e) => return Err(e),
            }
        }
        if params.mirror_training {
            progress.stage("describing mirrored training images", paths.len());
            descriptions.extend(describe_files_as(
                &params.descriptor,
                &params.image,
                &paths,
                true,
                progress,
            )?);
            labels.extend_from_within(..);
        }
        let model = Model::train_descriptions(
            params,
            set.classes.clone(),
            &descriptions,
            &labels,
            progress,
        )?;
        Ok((model, skipped))
    }

    /// Trains on in-memory grey images with their class indices.
    pub fn train_images(
        params: &TrainParams,
        classes: ClassSet,
        images: &[(GrayImage, usize)],
        progress: &dyn Progress,
    ) -> Result<Model> {
        params.check()?;
        progress.stage("describing training images", images.len());
        let descriptions: Vec<Description> = images
            .par_iter()
            .map_init(
                || Describer::new(&params.descriptor),
                |d, (img, _)| {
                    let d = d.as_mut().map_err(|e| Error::InvalidData(e.to_string()))?;
                    let out = d.describe_gray(img);
                    progress.advance(1);
                    out
                },
            )
            .collect::<Result<_>>()?;
        let labels: Vec<usize> = images.iter().map(|(_, c)| *c).collect();
        Model::train_descriptions(params, classes, &descriptions, &labels, progress)
    }

    /// Trains on laser scans with their class indices. Every scan must have the first one's
    /// beam geometry, which the model then requires of the scans it classifies.
    pub fn train_scans(
        params: &TrainParams,
        classes: ClassSet,
        scans: &[&Scan],
        labels: &[usize],
        progress: &dyn Progress,
    ) -> Result<Model> {
        let params = params_for_scans(params, scans)?;
        params.check()?;
        progress.stage("describing training scans", scans.len());
        let descriptions = describe_scans(&params.descriptor, scans, progress)?;
        Model::train_descriptions(&params, classes, &descriptions, labels, progress)
    }

    /// Trains from descriptions already computed with `params.descriptor`; with
    /// `params.calibration`, the evidence's temperature fitted too
    /// ([`EvidenceCalibration`](crate::EvidenceCalibration)): the integrators read
    /// ln P(Z | c) / T, T minimising the NLL of the held-out folds' frames.
    pub fn train_descriptions(
        params: &TrainParams,
        classes: ClassSet,
        descriptions: &[Description],
        labels: &[usize],
        progress: &dyn Progress,
    ) -> Result<Model> {
        let Some(calibration) = &params.calibration else {
            return Model::train_uncalibrated(params, classes, descriptions, labels, progress);
        };
        let mut model =
            Model::train_uncalibrated(params, classes.clone(), descriptions, labels, progress)?;
        let folds = calibration
            .fold_scheme
            .assign(labels, calibration.folds, calibration.seed);
        let mut held_out: Vec<(Vec<f64>, usize)> = Vec::with_capacity(labels.len());
        for f in 0..calibration.folds {
            let (train, test): (Vec<usize>, Vec<usize>) =
                (0..labels.len()).partition(|&i| folds[i] != f);
            if test.is_empty() {
                continue;
            }
            progress.stage(
                &format!("calibrating: fold {} of {}", f + 1, calibration.folds),
                1,
            );
            let pick = |idx: &[usize]| -> (Vec<Description>, Vec<usize>) {
                idx.iter()
                    .map(|&i| (descriptions[i].clone(), labels[i]))
                    .unzip()
            };
            let ((train_d, train_l), (test_d, test_l)) = (pick(&train), pick(&test));
            let fold_model = Model::train_uncalibrated(
                params,
                classes.clone(),
                &train_d,
                &train_l,
                &crate::progress::NoProgress,
            )
            .map_err(|e| {
                Error::InvalidData(format!(
                    "calibrating the evidence, fold {} of {}: {e}",
                    f + 1,
                    calibration.folds
                ))
            })?;
            let lls = fold_model.descriptions_log_likelihoods(&test_d)?;
            held_out.extend(lls.into_iter().zip(test_l));
            progress.advance(1);
        }
        let frames: Vec<(&[f64], usize)> =
            held_out.iter().map(|(p, t)| (p.as_slice(), *t)).collect();
        if let Some(t) = placekit_eval::calibration::fit_temperature(&frames) {
            model.set_temperature(t)?;
        }
        Ok(model)
    }

    /// Trains the classifier alone (no temperature fitted).
    fn train_uncalibrated(
        params: &TrainParams,
        classes: ClassSet,
        descriptions: &[Description],
        labels: &[usize],
        progress: &dyn Progress,
    ) -> Result<Model> {
        if descriptions.len() != labels.len() {
            return Err(Error::InvalidData(
                "one label per description is needed".into(),
            ));
        }
        if let Some(&bad) = labels.iter().find(|&&l| l >= classes.len()) {
            return Err(Error::InvalidData(format!(
                "label {bad} outside {} classes",
                classes.len()
            )));
        }
        if classes.len() < 2 {
            return Err(Error::InvalidData(format!(
                "training needs two classes or more, got {}: a model of one class would answer it for every frame with posterior 1",
                match classes.names().first() {
                    Some(c) => format!("only `{c}`"),
                    None => "none".into(),
                }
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
        let route = params.route()?;
        params.check()?;
        let data = (classes, descriptions, labels, images_per_class);
        let (nb_params, quantizer) = match route {
            Route::Boost(spec, boost) => return train_boost(params, spec, boost, data, progress),
            Route::Svm(spec, svm) => return train_svm(params, spec, svm, data, progress),
            Route::PerWindowKMeans(kp, nb) => (
                nb,
                train_per_window(params.descriptor.blocks(), kp, descriptions, progress)?,
            ),
            Route::Som(som, pca, nb) => (nb, train_som(som, pca, descriptions, progress)?),
        };
        let (classes, descriptions, labels, images_per_class) = data;
        let words: Vec<u32> = descriptions
            .iter()
            .map(|d| quantize(&quantizer, d))
            .collect::<Result<Vec<Vec<u32>>>>()?
            .concat();
        let nb =
            CodewordNaiveBayes::fit(nb_params, &classes, &codewords(&quantizer), &words, labels)?;
        Ok(Model::assemble(
            params,
            (classes, quantizer, Classifier::NaiveBayes(nb)),
            params.classifier.clone(),
            images_per_class,
            Vec::new(),
        ))
    }

    /// A trained model of `params`' settings with its trained parts, recording the classifier
    /// settings used (`used`: with the chosen C and γ for an SVM) and the grid searched.
    fn assemble(
        params: &TrainParams,
        (classes, quantizer, classifier): (ClassSet, Quantizer, Classifier),
        used: ClassifierSpec,
        images_per_class: Vec<usize>,
        grid: Vec<GridPoint>,
    ) -> Model {
        Model {
            classes,
            image: params.image.clone(),
            descriptor: params.descriptor.clone(),
            quantizer,
            classifier,
            temporal: params.temporal.clone(),
            provenance: Provenance {
                placekit_version: env!("CARGO_PKG_VERSION").to_string(),
                codebook: params.codebook.clone(),
                classifier: used,
                images_per_class,
                grid,
                config: None,
            },
            temperature: 1.0,
        }
    }
}

pub(super) fn train_per_window(
    (windows, bins): (usize, usize),
    kp: &KMeansParams,
    descriptions: &[Description],
    progress: &dyn Progress,
) -> Result<Quantizer> {
    let spatial: Vec<&placekit_vision::centrist::SpatialCentrist> = descriptions
        .iter()
        .map(|d| match d {
            Description::Spatial(s) if s.windows() == windows && s.bins() == bins => Ok(s),
            _ => Err(Error::InvalidData(
                "descriptions were computed with other settings".into(),
            )),
        })
        .collect::<Result<_>>()?;
    if spatial.len() < kp.k {
        return Err(Error::param(
            "k",
            format!(
                "{} codewords per sub-window but only {} training images; use --k {} or fewer",
                kp.k,
                spatial.len(),
                spatial.len()
            ),
        ));
    }
    progress.stage("clustering sub-window codebooks", windows);
    let codebooks: Vec<KMeans> = (0..windows)
        .into_par_iter()
        .map(|w| {
            let data: Vec<f32> = spatial
                .iter()
                .flat_map(|d| d.window(w).iter().copied())
                .collect();
            let p = KMeansParams {
                seed: SplitMix64::derive(kp.seed, w as u64).next_u64(),
                ..kp.clone()
            };
            let km = KMeans::fit(&p, &data, bins);
            progress.advance(1);
            km
        })
        .collect::<Result<_>>()?;
    Ok(Quantizer::PerWindowKMeans(codebooks))
}

pub(super) fn train_som(
    som: &SomParams,
    pca: Option<Components>,
    descriptions: &[Description],
    progress: &dyn Progress,
) -> Result<Quantizer> {
    let rows: Vec<&[f32]> = descriptions
        .iter()
        .map(|d| match d {
            Description::Global(v) => Ok(v.as_slice()),
            Description::Spatial(_) | Description::Sparse(_) | Description::Parts(_) => {
                Err(Error::InvalidData("a SOM needs global descriptions".into()))
            }
        })
        .collect::<Result<_>>()?;
    let dim = rows.first().map(|r| r.len()).unwrap_or(0);
    let data: Vec<f32> = rows.concat();
    progress.stage("fitting PCA and the self-organizing map", 2);
    let pca = pca.map(|c| Pca::fit(c, &data, dim)).transpose()?;
    progress.advance(1);
    let (data, dim) = match &pca {
        Some(p) => {
            let projected: Vec<Vec<f32>> = rows
                .par_iter()
                .map(|r| p.transform(r))
                .collect::<Result<_>>()?;
            (projected.concat(), p.k())
        }
        None => (data, dim),
    };
    let som = Som::fit(som, &data, dim)?;
    progress.advance(1);
    Ok(Quantizer::Som { pca, som })
}
/// The sum of one kernel per part of a combination, each exponential kernel's γ set to
/// 1 / its mean distance on the training vectors.
pub(super) fn kernel_sum(
    kernels: &[(PartKernel, f64)],
    fm: &FeatureMap,
    x: &Vectors,
    seed: u64,
) -> Result<Kernel> {
    let ranges = fm.part_ranges();
    if ranges.len() != kernels.len() || ranges.len() > MAX_SUM_PARTS {
        return Err(Error::param(
            "combine-kernels",
            format!(
                "{} kernels for a combination of {} descriptors",
                kernels.len(),
                ranges.len()
            ),
        ));
    }
    let mut parts = [None; MAX_SUM_PARTS];
    for (i, (&(kernel, weight), &(start, end))) in kernels.iter().zip(&ranges).enumerate() {
        let mut part = SumPart::new(kernel, weight, 1.0, start as u32, end as u32);
        if let Some(d) = mean_distance(x, seed, |a, b| part.distance(a, b)) {
            part.base_gamma = 1.0 / d;
        }
        parts[i] = Some(part);
    }
    let k = Kernel::Sum { parts, gamma: 1.0 };
    k.check()?;
    Ok(k)
}
/// What a classifier trains on: the classes, the descriptions, their labels and the count of
/// each class.
pub(super) type TrainingData<'a> = (ClassSet, &'a [Description], &'a [usize], Vec<usize>);

/// Feature map, optional grid search of C and γ, then the SVM with probability outputs.
pub(super) fn train_svm(
    params: &TrainParams,
    spec: &FeatureSpec,
    svm: &SvmSpec,
    (classes, descriptions, labels, images_per_class): TrainingData<'_>,
    progress: &dyn Progress,
) -> Result<Model> {
    let steps = 2 + usize::from(svm.search.is_some());
    progress.stage("fitting features and the SVM", steps);
    let (fm, x) = FeatureMap::fit_vectors(spec, &params.descriptor, descriptions)?;
    progress.advance(1);
    let mut chosen = svm.svm.clone();
    chosen.probability = true;
    if !svm.part_kernels.is_empty() {
        chosen.smo.kernel = kernel_sum(&svm.part_kernels, &fm, &x, chosen.seed)?;
    }
    let mut grid = Vec::new();
    // One distance matrix for the grid search and the final fit (γ changes, the kernel's
    // distances do not).
    let distances = placekit_learn::svm::distances(&chosen, &x);
    if let Some(g) = &svm.search {
        let scale = match g.relative_gamma {
            true => mean_distance(&x, chosen.seed, |a, b| chosen.smo.kernel.distance(a, b))
                .map_or(1.0, |d| 1.0 / d),
            false => 1.0,
        };
        let gammas: Vec<f64> = g.gammas.iter().map(|&v| v * scale).collect();
        grid = grid_search_prepared(
            &chosen,
            &g.cs,
            &gammas,
            &classes,
            &x,
            labels,
            Folds {
                count: g.folds,
                scheme: g.fold_scheme,
                score: g.cv_score,
            },
            chosen.seed,
            distances.as_ref(),
        )?;
        if let Some(b) = choose(&grid, g.c_rule) {
            chosen.smo.c = b.c;
            chosen.smo.kernel = chosen.smo.kernel.with_gamma(b.gamma);
        }
        progress.advance(1);
    }
    let model = Svm::fit_prepared(&chosen, &classes, &x, labels, distances.as_ref())?;
    progress.advance(1);
    let used = ClassifierSpec::Svm(Box::new(SvmSpec {
        svm: chosen,
        search: svm.search.clone(),
        part_kernels: svm.part_kernels.clone(),
    }));
    Ok(Model::assemble(
        params,
        (classes, Quantizer::Features(fm), Classifier::Svm(model)),
        used,
        images_per_class,
        grid,
    ))
}

/// Feature map, then the boosted classifier (Mozos et al. 2005).
pub(super) fn train_boost(
    params: &TrainParams,
    spec: &FeatureSpec,
    boost: &BoostParams,
    (classes, descriptions, labels, images_per_class): TrainingData<'_>,
    progress: &dyn Progress,
) -> Result<Model> {
    progress.stage("fitting features and boosting", 2);
    let (fm, x) = FeatureMap::fit_vectors(spec, &params.descriptor, descriptions)?;
    if fm.is_sparse() {
        return Err(Error::param(
            "classifier",
            "boosted stumps read dense feature vectors, not a sparse histogram",
        ));
    }
    progress.advance(1);
    let Vectors::Dense { dim, values } = x else {
        return Err(Error::InvalidData("dense features expected".into()));
    };
    let model = Boosted::fit(boost, &classes, &values, dim, labels)?;
    progress.advance(1);
    Ok(Model::assemble(
        params,
        (classes, Quantizer::Features(fm), Classifier::Boost(model)),
        params.classifier.clone(),
        images_per_class,
        Vec::new(),
    ))
}
