//! One labelled frame source for every per-frame protocol (issue 26): a timeline of frames,
//! each an image named by a sequence file (VPC tours, COLD runs) or a laser scan of a log or
//! a set of DR rooms, with its label and its group (the segment the integrators restart at).
//!
//! [`LabelledFrames::log_likelihoods`] is the describe stage, the only place that matches on
//! the frames' kind: images are read and described in parallel, a sequence that shows the same
//! image more than once (a virtual tour) describing it once; scans are described in parallel.
//! After it, ln P(Z_t | c) per frame, the road is one for both senses: the timeline
//! ([`LabelledFrames::timeline`]), the integrators and the scoring of
//! [`crate::experiment::run`]. Results do not depend on the thread count.

use std::borrow::Cow;
use std::collections::HashMap;
use std::path::PathBuf;

use placekit_core::{Error, Result};
use placekit_eval::dataset::{ScanSet, Sequence};
use placekit_laser::Scan;

use crate::describe::Sense;
use crate::pipeline::{describe_files_each, describe_scans, Model};
use crate::progress::Progress;

/// Labelled frames of one sense on one timeline.
#[derive(Clone, Copy, Debug)]
pub enum LabelledFrames<'a> {
    /// The images of a sequence, in its order (an image may be shown more than once).
    Images(&'a Sequence),
    /// Laser scans with their labels and groups (rooms, logs): a group is a segment.
    Scans(&'a ScanSet),
}

impl<'a> From<&'a Sequence> for LabelledFrames<'a> {
    fn from(sequence: &'a Sequence) -> Self {
        LabelledFrames::Images(sequence)
    }
}

impl<'a> From<&'a ScanSet> for LabelledFrames<'a> {
    fn from(set: &'a ScanSet) -> Self {
        LabelledFrames::Scans(set)
    }
}

impl<'a> LabelledFrames<'a> {
    /// The frames' labels, segments and time stamps (the scans' sequence has no image paths).
    pub fn timeline(&self) -> Cow<'a, Sequence> {
        match *self {
            LabelledFrames::Images(sequence) => Cow::Borrowed(sequence),
            LabelledFrames::Scans(set) => Cow::Owned(Sequence::from(set)),
        }
    }

    /// The number of frames.
    pub fn len(&self) -> usize {
        match self {
            LabelledFrames::Images(sequence) => sequence.len(),
            LabelledFrames::Scans(set) => set.len(),
        }
    }

    /// True if there is no frame.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Which sensor recorded the frames.
    pub fn sense(&self) -> Sense {
        match self {
            LabelledFrames::Images(_) => Sense::Camera,
            LabelledFrames::Scans(_) => Sense::Laser,
        }
    }

    /// ln P(Z_t | c) for every frame under `model`: the describe stage. The first frame that
    /// cannot be described (an unreadable image, a scan of another geometry) is the error.
    pub fn log_likelihoods(&self, model: &Model, progress: &dyn Progress) -> Result<Vec<Vec<f64>>> {
        match *self {
            LabelledFrames::Images(sequence) => {
                let (unique, frame_image) = distinct_images(sequence)?;
                let lls = file_log_likelihoods(model, unique, progress)?;
                Ok(frame_image.iter().map(|&k| lls[k].clone()).collect())
            }
            LabelledFrames::Scans(set) => {
                let scans: Vec<&Scan> = set.scans.iter().collect();
                progress.stage("classifying scans", scans.len());
                let descriptions = describe_scans(model.descriptor(), &scans, progress)?;
                model.descriptions_log_likelihoods(&descriptions)
            }
        }
    }
}

impl LabelledFrames<'_> {
    /// The evidence of every frame, going on past frames that cannot be described (a robot's
    /// stream must not stop at one bad image): [`SequenceEvidence::frame`] gives each frame's
    /// ln P(Z_t | c) or its error. Scans are all described (a scan of another geometry is an
    /// error for the whole set).
    pub fn evidence(&self, model: &Model, progress: &dyn Progress) -> Result<SequenceEvidence> {
        match *self {
            LabelledFrames::Images(sequence) => sequence_evidence(model, sequence, progress),
            LabelledFrames::Scans(_) => {
                let lls = self.log_likelihoods(model, progress)?;
                Ok(SequenceEvidence {
                    frame_image: (0..lls.len()).collect(),
                    per_image: lls.into_iter().map(Ok).collect(),
                })
            }
        }
    }

    /// What names frame `i` in a classification's output: its image path, or the scan's
    /// group (log, room file) and time stamp, `GROUP#t=SECONDS`.
    pub fn frame_name(&self, i: usize) -> PathBuf {
        match *self {
            LabelledFrames::Images(sequence) => sequence.frames[i].path.clone().unwrap_or_default(),
            LabelledFrames::Scans(set) => PathBuf::from(format!(
                "{}#t={}",
                set.groups[set.group[i]], set.scans[i].timestamp
            )),
        }
    }
}

/// ln P(Z | c) for each file, in parallel; the first unreadable file (in order) is the error.
pub(crate) fn file_log_likelihoods(
    model: &Model,
    paths: Vec<PathBuf>,
    progress: &dyn Progress,
) -> Result<Vec<Vec<f64>>> {
    file_log_likelihoods_each(model, paths, progress)?
        .into_iter()
        .collect()
}

/// ln P(Z | c) for each file that can be read, in parallel; an unreadable file gets its error
/// and the others are still classified.
fn file_log_likelihoods_each(
    model: &Model,
    paths: Vec<PathBuf>,
    progress: &dyn Progress,
) -> Result<Vec<Result<Vec<f64>>>> {
    progress.stage("classifying images", paths.len());
    let refs: Vec<&std::path::Path> = paths.iter().map(|p| p.as_path()).collect();
    let described = describe_files_each(
        model.descriptor(),
        model.image_loader(),
        &refs,
        false,
        progress,
    )?;
    // The readable descriptions moved out (one batch for the classifier), errors left in place.
    let mut readable = Vec::with_capacity(described.len());
    let slots: Vec<Result<()>> = described
        .into_iter()
        .map(|d| d.map(|d| readable.push(d)))
        .collect();
    let mut lls = model.descriptions_log_likelihoods(&readable)?.into_iter();
    Ok(slots
        .into_iter()
        .map(|s| s.map(|()| lls.next().unwrap_or_default()))
        .collect())
}

/// Per-frame evidence of a sequence in which some images may be unreadable: each distinct
/// image described once, its ln P(Z | c) or the error that stopped it.
pub struct SequenceEvidence {
    per_image: Vec<Result<Vec<f64>>>,
    frame_image: Vec<usize>,
}

impl SequenceEvidence {
    /// ln P(Z_t | c) of frame `i`, or why its image could not be classified.
    pub fn frame(&self, i: usize) -> std::result::Result<&[f64], &Error> {
        match &self.per_image[self.frame_image[i]] {
            Ok(ll) => Ok(ll),
            Err(e) => Err(e),
        }
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.frame_image.len()
    }

    /// True if there is no frame.
    pub fn is_empty(&self) -> bool {
        self.frame_image.is_empty()
    }
}

/// The evidence of every frame of `sequence`, going on past unreadable images (a robot's
/// stream must not stop at one bad frame): [`SequenceEvidence::frame`] gives each frame's
/// evidence or its error. A frame without an image path is an error for the whole sequence.
pub fn sequence_evidence(
    model: &Model,
    sequence: &Sequence,
    progress: &dyn Progress,
) -> Result<SequenceEvidence> {
    let (unique, frame_image) = distinct_images(sequence)?;
    Ok(SequenceEvidence {
        per_image: file_log_likelihoods_each(model, unique, progress)?,
        frame_image,
    })
}

/// The distinct image paths of `sequence` in first-seen order, and each frame's index into
/// them.
fn distinct_images(sequence: &Sequence) -> Result<(Vec<PathBuf>, Vec<usize>)> {
    let mut unique: Vec<PathBuf> = Vec::new();
    let mut index: HashMap<&std::path::Path, usize> = HashMap::new();
    let mut frame_image = Vec::with_capacity(sequence.len());
    for (i, f) in sequence.frames.iter().enumerate() {
        let p = f.path.as_deref().ok_or_else(|| {
            Error::InvalidData(format!("frame {i} of the sequence has no image path"))
        })?;
        let k = *index.entry(p).or_insert_with(|| {
            unique.push(p.to_path_buf());
            unique.len() - 1
        });
        frame_image.push(k);
    }
    Ok((unique, frame_image))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::TrainParams;
    use crate::progress::NoProgress;
    use placekit_eval::dataset::synthetic::SyntheticWorld;
    use placekit_eval::dataset::Frame;
    use placekit_laser::sensor::SensorModel;
    use placekit_laser::world::floorplan::{build, FloorplanParams};

    /// `run`'s outputs are the model's stream pushed frame by frame (the robot's online
    /// path), reset at every segment: one road after the describe stage.
    fn assert_run_is_the_stream(
        model: &Model,
        frames: LabelledFrames,
        push: impl Fn(&mut crate::Stream<&Model>, usize) -> Result<crate::FrameOutput>,
    ) {
        let run = crate::experiment::run(model, frames, None, &NoProgress).unwrap();
        let timeline = frames.timeline();
        assert_eq!(run.outputs.len(), frames.len());
        let mut stream = model.stream().unwrap();
        for (i, out) in run.outputs.iter().enumerate() {
            if timeline.restarts_at(i, false) {
                stream.reset();
            }
            let online = push(&mut stream, i).unwrap();
            assert_eq!(online.predicted, out.predicted, "frame {i}");
            assert_eq!(online.filtered, out.filtered, "frame {i}");
            for (a, b) in online.posterior().iter().zip(out.posterior()) {
                assert!((a - b).abs() < 1e-9, "frame {i}: {a} against {b}");
            }
        }
        let scored = run.truth.iter().flatten().count();
        assert_eq!(run.unfiltered.report().frames, scored as u64);
        assert!(scored > 0);
    }

    #[test]
    fn images_run_as_their_stream_each_distinct_image_described_once() {
        let world = SyntheticWorld::new(3);
        let train = world.training_set(20, 0.0).unwrap();
        let mut params = TrainParams::default();
        params.kmeans_mut().unwrap().k = 8;
        let model = Model::train_images(&params, world.classes(), &train, &NoProgress).unwrap();
        let dir = tempfile::tempdir().unwrap();
        // 12 frames over 6 images (a virtual tour shows each twice), in two segments.
        let images: Vec<_> = (0..6)
            .map(|k| {
                let img = world.image(k % 4, 500 + k as u64).unwrap();
                let path = dir.path().join(format!("{k}.pgm"));
                crate::demo::write_pgm(&path, &img).unwrap();
                (path, img, world.classes().name(k % 4).to_string())
            })
            .collect();
        let order = [0, 1, 1, 2, 0, 3, 4, 5, 5, 4, 2, 3];
        let sequence = Sequence {
            frames: order
                .iter()
                .enumerate()
                .map(|(i, &k)| Frame {
                    path: Some(images[k].0.clone()),
                    label: Some(images[k].2.clone()),
                    segment: u32::from(i >= 6),
                    time: None,
                })
                .collect(),
        };
        let frames = LabelledFrames::from(&sequence);
        assert_eq!((frames.len(), frames.sense()), (12, Sense::Camera));
        let lls = frames.log_likelihoods(&model, &NoProgress).unwrap();
        assert_eq!(lls[1], lls[2], "one image, one description");
        assert_run_is_the_stream(&model, frames, |s, i| s.push(&images[order[i]].1));
        // A frame without evidence reaches the visitor as its error and is skipped by the
        // integrator: the others are what a stream fed without it gives.
        let mut seen = Vec::new();
        crate::experiment::walk_frames(
            &model,
            &sequence,
            |i| {
                if i == 3 {
                    Err("unreadable")
                } else {
                    Ok(lls[i].as_slice())
                }
            },
            |i, o| -> Result<()> {
                seen.push((i, o.map(|o| o.filtered_log_posterior)));
                Ok(())
            },
        )
        .unwrap();
        assert_eq!(seen.len(), 12);
        let mut stream = model.stream().unwrap();
        for (i, got) in seen {
            if sequence.restarts_at(i, false) {
                stream.reset();
            }
            match got {
                Err(e) => assert_eq!((i, e), (3, "unreadable")),
                Ok(p) => assert_eq!(
                    p,
                    stream
                        .push_log_likelihood(&lls[i])
                        .unwrap()
                        .filtered_log_posterior
                ),
            }
        }
    }

    #[test]
    fn scans_run_as_their_stream_one_segment_per_group() {
        let p = FloorplanParams {
            scale: Some(1.0),
            ..FloorplanParams::default()
        };
        let mut w = build(&placekit_laser::world::generated::apartment(1), "a", &p).unwrap();
        let t = placekit_laser::tour::TourParams {
            scans: Some(12),
            ..Default::default()
        };
        let sensor = SensorModel::hokuyo_urg04lx();
        let mut set = ScanSet::default();
        for (g, room) in [0, 1].into_iter().enumerate() {
            for s in placekit_laser::tour::room_tour(&mut w, room, &sensor, &t).unwrap() {
                set.scans.push(s.scan);
                set.labels.push(Some(format!("room{room}")));
                set.group.push(g);
            }
            set.groups.push(format!("room {room}"));
        }
        let classes = set.classes(None).unwrap();
        let model = crate::experiment::train_scan_set(
            &TrainParams::mozos_adaboost(),
            &set,
            &classes,
            1,
            &NoProgress,
        )
        .unwrap();
        let frames = LabelledFrames::from(&set);
        assert_eq!((frames.len(), frames.sense()), (24, Sense::Laser));
        let timeline = frames.timeline();
        assert!(timeline.restarts_at(12, false) && !timeline.restarts_at(11, false));
        assert_run_is_the_stream(&model, frames, |s, i| s.push_scan(&set.scans[i]));
    }
}
