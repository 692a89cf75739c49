//! The demo: the whole VPC pipeline on a synthetic world the project draws itself.
//!
//! Trains on views of four synthetic room types, then runs a tour through the rooms. In both,
//! about a third of the frames are non-characteristic (wall close-ups, alike in every room),
//! as in video a robot records, and in the tour transitions between rooms are unlabelled. It
//! reports per-frame accuracy with and without the Bayesian filter. The images are procedural drawings, not photographs: the demo shows the
//! machinery working end to end; real accuracy figures are in `docs/experiments.md`.
//!
//! With an output folder, everything is also written there (PGM images in the folder-per-class
//! layout, the tour as `tour.csv`, the model, the timeline plot) so that the CLI can be tried
//! on it.

use std::path::Path;

use placekit_core::fsio::write_atomic;
use placekit_core::{Error, GrayImage, Result};
use placekit_eval::dataset::synthetic::SyntheticWorld;
use placekit_eval::dataset::{Frame, Sequence};
use placekit_eval::metrics::{Confusion, Report};
use placekit_eval::plot::{timeline, Track};

use crate::pipeline::{CodebookSpec, Model, TrainParams};
use crate::progress::Progress;
use placekit_learn::kmeans::KMeansParams;

/// Demo settings.
#[derive(Clone, Debug)]
pub struct DemoParams {
    /// Seed of the world and of training. By default, 2009.
    pub seed: u64,
    /// Training images per room type. By default, 60.
    pub train_per_class: usize,
    /// Room visits in the tour. By default, 12.
    pub visits: usize,
    /// Fraction of non-characteristic frames, in training and in the tour. By default, 0.35.
    pub uninformative: f64,
    /// Codewords per sub-window (fewer than the paper's 50: the training set is small).
    /// By default, 16.
    pub k: usize,
}

impl Default for DemoParams {
    fn default() -> Self {
        DemoParams {
            seed: 2009,
            train_per_class: 60,
            visits: 12,
            uninformative: 0.35,
            k: 16,
        }
    }
}

/// What the demo measured.
#[derive(Clone, Debug)]
pub struct DemoReport {
    /// The trained model.
    pub model: Model,
    /// Per-frame decisions of the classifier alone.
    pub unfiltered: Report,
    /// Decisions with the Bayesian filter.
    pub filtered: Report,
    /// Frames in the tour (scored and unscored).
    pub tour_frames: usize,
}

fn write_pgm(path: &Path, img: &GrayImage) -> Result<()> {
    let mut bytes = format!("P5\n{} {}\n255\n", img.width(), img.height()).into_bytes();
    bytes.extend_from_slice(img.as_slice());
    write_atomic(path, &bytes)
}

fn mkdir(p: &Path) -> Result<()> {
    std::fs::create_dir_all(p).map_err(|e| Error::io(p, e))
}

/// Runs the demo; writes its files under `out` if given.
pub fn run(params: &DemoParams, out: Option<&Path>, progress: &dyn Progress) -> Result<DemoReport> {
    let world = SyntheticWorld::new(params.seed);
    let classes = world.classes();
    let train = world.training_set(params.train_per_class, params.uninformative)?;
    let tp = TrainParams {
        codebook: CodebookSpec::PerWindowKMeans(KMeansParams {
            k: params.k,
            seed: params.seed,
            ..KMeansParams::default()
        }),
        ..TrainParams::default()
    };
    let model = Model::train_images(&tp, classes.clone(), &train, progress)?;
    let tour = world.tour(params.visits, params.uninformative)?;
    progress.stage("running the tour", tour.len());
    let mut stream = model.stream()?;
    let mut filtered = Confusion::new(classes.clone());
    let mut unfiltered = Confusion::new(classes.clone());
    let mut tracks = [
        Track {
            name: "ground truth".into(),
            labels: Vec::new(),
        },
        Track {
            name: "filtered".into(),
            labels: Vec::new(),
        },
        Track {
            name: "unfiltered".into(),
            labels: Vec::new(),
        },
    ];
    for (img, truth) in &tour {
        let o = stream.push(img)?;
        if let Some(t) = *truth {
            filtered.add(t, o.filtered);
            unfiltered.add(t, o.predicted);
        }
        tracks[0].labels.push(*truth);
        tracks[1].labels.push(Some(o.filtered));
        tracks[2].labels.push(Some(o.predicted));
        progress.advance(1);
    }
    if let Some(dir) = out {
        progress.stage("writing the demo files", train.len() + tour.len());
        for (i, (img, c)) in train.iter().enumerate() {
            let d = dir.join("train").join(classes.name(*c));
            mkdir(&d)?;
            write_pgm(&d.join(format!("{i:04}.pgm")), img)?;
            progress.advance(1);
        }
        let tour_dir = dir.join("tour");
        mkdir(&tour_dir)?;
        let mut seq = Sequence::default();
        for (i, (img, truth)) in tour.iter().enumerate() {
            let name = format!("{i:05}.pgm");
            write_pgm(&tour_dir.join(&name), img)?;
            seq.frames.push(Frame {
                path: Some(Path::new("tour").join(name)),
                label: Some(
                    truth
                        .map(|t| classes.name(t).to_string())
                        .unwrap_or_else(|| "transition".into()),
                ),
                segment: 0,
                time: None,
            });
            progress.advance(1);
        }
        write_atomic(&dir.join("tour.csv"), seq.to_csv()?.as_bytes())?;
        crate::model_file::save(&model, &dir.join("model.placekit"))?;
        timeline(
            &dir.join("timeline.png"),
            classes.names(),
            &tracks,
            "placekit demo (synthetic world): ground truth, filtered and unfiltered predictions",
        )?;
    }
    Ok(DemoReport {
        model,
        unfiltered: unfiltered.report(),
        filtered: filtered.report(),
        tour_frames: tour.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::NoProgress;

    #[test]
    fn demo_learns_the_synthetic_rooms_and_the_filter_helps() {
        let d = tempfile::tempdir().unwrap();
        let r = run(&DemoParams::default(), Some(d.path()), &NoProgress).unwrap();
        // Four rooms: chance is 25 %. A third of the tour frames are uninformative, so single
        // frames cannot reach 100 %; the filter must recover most of them.
        assert!(
            r.unfiltered.mean_class_accuracy > 0.5,
            "{}",
            r.unfiltered.table()
        );
        assert!(
            r.filtered.mean_class_accuracy > r.unfiltered.mean_class_accuracy + 0.1,
            "{}\n{}",
            r.unfiltered.table(),
            r.filtered.table()
        );
        assert!(d.path().join("model.placekit").is_file());
        assert!(d.path().join("timeline.png").is_file());
        let seq = Sequence::read(&d.path().join("tour.csv")).unwrap();
        assert_eq!(seq.len(), r.tour_frames);
        assert!(seq.frames[0].path.as_ref().unwrap().is_file());
    }
}
