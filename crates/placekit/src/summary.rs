//! The text that describes a trained model, a line a stage: what `placekit describe-model`
//! prints, what `placekit train` says when it has trained, and Python's `Model.summary()`.
//! One copy, so that every face of the library says the same.

use std::fmt::Write as _;
use std::path::Path;

use placekit_learn::adaboost::Boosted;

use crate::{model_file, ClassifierSpec, Model, TemporalModel, TrainParams};

/// `describe-model`'s text: the file (its size and format version), then [`model`].
pub fn model_file(m: &Model, path: &Path, bytes: &[u8]) -> String {
    let version = model_file::format_version(bytes).unwrap_or(model_file::FORMAT_VERSION);
    let converted = if version == model_file::FORMAT_VERSION {
        String::new()
    } else {
        format!(", read as {}", model_file::FORMAT_VERSION)
    };
    format!(
        "model file      {} ({} bytes, format version {version}{converted})\n{}",
        path.display(),
        bytes.len(),
        model(m)
    )
}

/// A model, a line a stage: provenance, classes, descriptor, codebook, classifier (and its
/// cross-validation grid), temporal integration and the images it reads.
pub fn model(m: &Model) -> String {
    let mut s = String::new();
    macro_rules! line {
        ($($arg:tt)*) => {{
            let _ = writeln!(s, $($arg)*);
        }};
    }
    let p = m.provenance();
    line!("trained by      placekit {}", p.placekit_version);
    if p.config.is_some() {
        line!("configuration   recorded (describe-model --config prints it)");
    }
    line!("classes         {}", m.classes().names().join(", "));
    line!(
        "training images {}",
        m.classes()
            .names()
            .iter()
            .zip(&p.images_per_class)
            .map(|(n, c)| format!("{n} {c}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    line!("descriptor      {}", m.descriptor().summary());
    line!(
        "codebook        {} (seed {})",
        codebook(m),
        p.codebook.seed()
    );
    line!("classifier      {}", classifier(m));
    for g in &p.grid {
        line!(
            "  grid          C = {}, gamma = {:.6}: {:.2}% cross-validated (± {:.2} over the folds)",
            g.c,
            g.gamma,
            100.0 * g.accuracy,
            100.0 * g.se
        );
    }
    if m.temperature() != 1.0 {
        line!(
            "evidence        divided by the temperature T = {:.4} (fitted by cross-validation on the training frames)",
            m.temperature()
        );
    }
    match m.temporal() {
        TemporalModel::None => line!("temporal        none"),
        TemporalModel::BayesFilter(f) => {
            line!("temporal        Bayesian filter, p_stay = {}", f.p_stay)
        }
        TemporalModel::Window(w) => line!(
            "temporal        window of {} frames, reset {:?}",
            w.length
                .map(|l| l.to_string())
                .unwrap_or_else(|| "all (L = inf)".into()),
            w.reset
        ),
    }
    let l = m.image_loader();
    line!(
        "images          {}, at most {} pixels",
        l.width
            .map(|w| format!("resized to width {w}"))
            .unwrap_or_else(|| "full size".into()),
        l.max_pixels
    );
    s
}

/// The temporal integrator in a few words, its window counted in `unit` (frames, scans).
pub fn integrator(m: &Model, unit: &str) -> String {
    match m.temporal() {
        TemporalModel::None => "none".into(),
        TemporalModel::BayesFilter(b) => format!("Bayesian filter, p_stay = {}", b.p_stay),
        TemporalModel::Window(w) => format!(
            "window of {} {unit}",
            w.length
                .map(|l| l.to_string())
                .unwrap_or_else(|| "all".into())
        ),
    }
}

/// The codebook stage (or the feature map of a discriminative model).
pub fn codebook(m: &Model) -> String {
    match m.quantizer() {
        crate::Quantizer::PerWindowKMeans(cb) => {
            let iters: Vec<usize> = cb.iter().map(|k| k.iterations).collect();
            format!(
                "k-means++ per sub-window: {} codebooks of K = {}, Lloyd iterations {}..{}",
                cb.len(),
                cb.first().map(|k| k.k()).unwrap_or(0),
                iters.iter().min().unwrap_or(&0),
                iters.iter().max().unwrap_or(&0)
            )
        }
        crate::Quantizer::Som { pca, som } => format!(
            "{}toroidal SOM {s}x{s}: quantization error {:.4}, topographic error {:.4}",
            pca.as_ref()
                .map(|p| format!(
                    "PCA {} -> {} ({:.1}% of the variance), ",
                    p.dim(),
                    p.k(),
                    100.0 * p.explained_variance.iter().sum::<f64>()
                        / p.total_variance.max(f64::MIN_POSITIVE)
                ))
                .unwrap_or_default(),
            som.quantization_error,
            som.topographic_error,
            s = som.side()
        ),
        crate::Quantizer::Features(fm) => format!(
            "no codebook: {} feature vectors of {} values{}{}{}{}",
            if fm.is_sparse() { "sparse" } else { "dense" },
            fm.dim(),
            fm.spec()
                .power
                .map(|p| format!(", values to the power {p}"))
                .unwrap_or_default(),
            fm.spec()
                .block_pca
                .map(|k| format!(", PCA to {k} per block"))
                .unwrap_or_default(),
            if fm.spec().standardise {
                ", blocks standardised"
            } else {
                ""
            },
            if fm.spec().scale {
                ", scaled to [-1, 1]"
            } else {
                ""
            }
        ),
    }
}

/// The classifier, with the point its cross-validation chose.
pub fn classifier(m: &Model) -> String {
    match (m.classifier(), &m.provenance().classifier) {
        (crate::Classifier::Svm(svm), ClassifierSpec::Svm(spec)) => {
            let iters: usize = svm.machines().iter().map(|x| x.iterations).sum();
            format!(
                "one-vs-one SVM, {:?}, C = {}, {} machines, {} support vectors, {} solver iterations, Platt + pairwise coupling{}",
                svm.kernel(),
                spec.svm.smo.c,
                svm.machines().len(),
                svm.support_vectors(),
                iters,
                spec.search
                    .as_ref()
                    .and_then(|s| placekit_learn::svm::cross_validation::choose(
                        &m.provenance().grid,
                        s.c_rule
                    ))
                    .map(|b| format!(
                        "; {}-fold CV accuracy {:.2}% at the chosen point",
                        spec.search.as_ref().map_or(0, |s| s.folds),
                        100.0 * b.accuracy
                    ))
                    .unwrap_or_default()
            )
        }
        (_, ClassifierSpec::NaiveBayes(nb)) => format!(
            "naive Bayes over codewords, alpha = {}, {:?} prior",
            nb.alpha, nb.prior
        ),
        (crate::Classifier::Boost(b), _) => boosted(m, b),
        _ => "inconsistent classifier".into(),
    }
}

/// What `describe-model` says of a boosted classifier.
fn boosted(m: &Model, b: &Boosted) -> String {
    let names = m.classes().names();
    let structure = match b.order() {
        Some(o) => format!(
            "decision list {}",
            o.iter()
                .map(|&c| names[c].as_str())
                .collect::<Vec<_>>()
                .join(" > ")
        ),
        None => "one against the rest".into(),
    };
    let trained: Vec<String> = b
        .stages()
        .iter()
        .map(|s| s.boost.rounds().to_string())
        .collect();
    let grid = if b.rounds_grid.is_empty() {
        String::new()
    } else {
        format!(
            "; rounds by CV: {}",
            b.rounds_grid
                .iter()
                .map(|(t, a)| format!("{t} {:.2}%", 100.0 * a))
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    format!(
        "boosted decision stumps (Mozos et al. 2005): {structure}, {} rounds used (trained {}), Platt-calibrated margins{grid}",
        b.rounds(),
        trained.join("/")
    )
}

/// The classifier a set of training parameters will train (before training: no model yet).
pub fn training_params(p: &TrainParams) -> String {
    match &p.classifier {
        crate::ClassifierSpec::Boost(b) => format!(
            "boosted stumps, {:?}, {} rounds{}",
            b.multiclass,
            b.rounds,
            b.rounds_search
                .as_ref()
                .map(|s| format!(" (chosen among {:?} by {}-fold CV)", s.candidates, s.folds))
                .unwrap_or_default()
        ),
        crate::ClassifierSpec::Svm(s) => format!(
            "SVM {:?}, C = {}{}",
            s.svm.smo.kernel,
            s.svm.smo.c,
            s.search
                .as_ref()
                .map(|g| format!(" (C among {:?} by {}-fold CV)", g.cs, g.folds))
                .unwrap_or_default()
        ),
        crate::ClassifierSpec::NaiveBayes(_) => "naive Bayes".into(),
    }
}

/// How a protocol that trains one model per fold is configured, for a report's page.
pub fn protocol_config(config: &crate::config::TrainConfig) -> placekit_core::Result<String> {
    Ok(format!(
        "each fold trains its own model with this configuration (train --config accepts it):\n\n{}",
        config.to_toml()?
    ))
}

/// Images per class of `set`, as `name count` pairs.
pub fn image_counts(set: &placekit_eval::dataset::ImageSet) -> String {
    set.classes
        .names()
        .iter()
        .zip(set.class_counts())
        .map(|(n, c)| format!("{n} {c}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Scans per class of `set`, as `name count` pairs.
pub fn scan_counts(
    set: &placekit_eval::dataset::ScanSet,
    classes: &placekit_core::ClassSet,
) -> String {
    let (_, labels) = set.labelled(classes);
    classes
        .names()
        .iter()
        .enumerate()
        .map(|(c, n)| format!("{n} {}", labels.iter().filter(|&&l| l == c).count()))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The note that an SVM's kernel matrices for `images` training images will not fit the
/// memory budget, when they will not.
pub fn matrix_budget_note(params: &TrainParams, images: usize) -> Option<String> {
    let (need, budget) = params.svm_matrix_budget(images)?;
    (need > budget).then(|| format!(
        "note: the kernel matrices of {images} training images need {need:.0} MB, over --svm-cache-mb {budget}: the kernel parts left without a matrix (the cheapest to evaluate; all of them when not one matrix fits) will be evaluated on the fly (slower); raise --svm-cache-mb to {:.0} or more",
        need.ceil() + 1.0
    ))
}

/// A trained model's stages on one line: descriptor; codebook; classifier (what `train` says
/// it trained).
pub fn stages(m: &Model) -> String {
    format!(
        "{}; {}; {}",
        m.descriptor().summary(),
        codebook(m),
        classifier(m)
    )
}
