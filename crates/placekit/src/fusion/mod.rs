//! Camera + laser fusion (issue 27, item 3): several models over one class set feed one
//! belief, each frame at its own time stamp.
//!
//! None of the four papers fuses senses (Uršič et al. 2013 name "fusion with vision-based
//! approaches" as future work). placekit's fusion:
//!
//! - **One class set** ([`FusedClasses`]): each model's classes renamed by the class map
//!   (`entrance_hall = "corridor"`: the camera's name for what the laser calls a corridor),
//!   then the classes every model knows, in the first model's order. A frame is scored when
//!   its label, renamed the same way, is one of them.
//! - **One timeline** ([`Track`], [`fuse`]): every model's frames (a camera track's images, a
//!   laser log's scans), each with its time stamp and its calibrated evidence
//!   ln P(Z | c) / T (the model's temperature, `train --calibrate`), merged in time order; the
//!   [`FusionFilter`] predicts over the time since the last frame and updates with the frame's
//!   weighted evidence. Weights 1 are the product of calibrated likelihoods; learned weights
//!   ([`learn_weights`], on training tours) a log-linear pool.
//! - **Offline**, the same run smoothed over the same time-dependent transitions
//!   (forward-backward and Viterbi, [`placekit_temporal::forward_backward_timed`]).
//!
//! A [`FusionConfig`] (TOML) names the models, their weights, the class map and the switch
//! rate: `eval --save-fusion` writes one with weights learned on the tours it evaluated,
//! `eval --fusion` and `classify --fusion` read it.

mod config;
mod stream;
mod weights;

use placekit_core::logspace::arg_max;
use placekit_core::{ClassSet, Error, Result};
use placekit_eval::dataset::Sequence;
use placekit_eval::metrics::Confusion;
use placekit_temporal::{
    forward_backward_timed, viterbi_timed, FrameWeighting, FusionFilter, Transitions,
};

use crate::pipeline::Model;

pub use config::{FusionConfig, DEFAULT_SWITCH_RATE};
pub use stream::FusedStream;
pub use weights::{fused_nll, learn_weights, WEIGHT_RANGE};

/// The class set several models share, and where each model keeps each of its classes.
#[derive(Clone, Debug, PartialEq)]
pub struct FusedClasses {
    /// The fused classes.
    pub classes: ClassSet,
    /// Per model, per fused class, the model's own class index.
    pub columns: Vec<Vec<usize>>,
    /// The class map: a model's (or a label's) name -> the fused name.
    pub map: Vec<(String, String)>,
}

impl FusedClasses {
    /// The classes of `models` renamed by `map`, those every model has, in the first model's
    /// order. At least one must remain.
    pub fn new(models: &[&Model], map: &[(String, String)]) -> Result<FusedClasses> {
        let names: Vec<Vec<String>> = models
            .iter()
            .map(|m| m.classes().names().to_vec())
            .collect();
        FusedClasses::of_names(&names, map)
    }

    /// [`FusedClasses::new`] over the models' class names.
    pub fn of_names(models: &[Vec<String>], map: &[(String, String)]) -> Result<FusedClasses> {
        let rename = |n: &str| -> String {
            map.iter()
                .find(|(from, _)| from == n)
                .map_or(n, |(_, to)| to.as_str())
                .to_string()
        };
        let renamed: Vec<Vec<String>> = models
            .iter()
            .map(|m| m.iter().map(|n| rename(n)).collect())
            .collect();
        let first = renamed
            .first()
            .ok_or_else(|| Error::usage("fusion needs at least one model"))?;
        let shared: Vec<String> = first
            .iter()
            .filter(|n| renamed.iter().all(|r| r.contains(n)))
            .cloned()
            .collect();
        if shared.is_empty() {
            let sets: Vec<String> = renamed.iter().map(|r| r.join(", ")).collect();
            return Err(Error::usage(format!(
                "the models share no class (after the class map): [{}]; map one model's names onto the other's (e.g. --class-map entrance_hall=corridor)",
                sets.join("] and [")
            )));
        }
        let columns = renamed
            .iter()
            .map(|r| {
                shared
                    .iter()
                    .map(|n| r.iter().position(|m| m == n).unwrap_or(0))
                    .collect()
            })
            .collect();
        Ok(FusedClasses {
            classes: ClassSet::new(shared)?,
            columns,
            map: map.to_vec(),
        })
    }

    /// The fused class of a frame label (renamed by the map), if it is one.
    pub fn class_of(&self, label: &str) -> Option<usize> {
        let name = self
            .map
            .iter()
            .find(|(from, _)| from == label)
            .map_or(label, |(_, to)| to.as_str());
        self.classes.index_of(name)
    }
}

/// One sensor's frames on the fused timeline.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    /// Each frame's time stamp, seconds.
    pub times: Vec<f64>,
    /// Each frame's calibrated evidence over the fused classes.
    pub lls: Vec<Vec<f64>>,
    /// Each frame's fused class, if scored.
    pub truth: Vec<Option<usize>>,
}

impl Track {
    /// Model `index`'s evidence `lls` (over its own classes, one row per frame of `timeline`)
    /// as a track over the fused classes. Every frame needs a time stamp.
    pub fn new(
        fused: &FusedClasses,
        index: usize,
        timeline: &Sequence,
        lls: &[Vec<f64>],
    ) -> Result<Track> {
        let columns = fused
            .columns
            .get(index)
            .ok_or_else(|| Error::InvalidData(format!("no model {index} in the fusion")))?;
        if lls.len() != timeline.len() {
            return Err(Error::InvalidData(format!(
                "{} evidence rows for {} frames",
                lls.len(),
                timeline.len()
            )));
        }
        let times = timeline
            .frames
            .iter()
            .enumerate()
            .map(|(i, f)| {
                f.time.ok_or_else(|| {
                    Error::InvalidData(format!(
                        "frame {} has no time stamp (fusion orders frames by time: a camera track needs the time column of make-tour --laser-tour)",
                        i + 1
                    ))
                })
            })
            .collect::<Result<Vec<f64>>>()?;
        Ok(Track {
            times,
            lls: lls
                .iter()
                .map(|row| columns.iter().map(|&c| row[c]).collect())
                .collect(),
            truth: timeline
                .frames
                .iter()
                .map(|f| f.label.as_deref().and_then(|l| fused.class_of(l)))
                .collect(),
        })
    }

    /// The number of frames.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// True if there is no frame.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }
}

/// One run of several tracks fused: per message, in time order.
#[derive(Clone, Debug, PartialEq)]
pub struct FusedRun {
    /// Per message, its track and frame, in time order (ties: the lower track first).
    pub events: Vec<(usize, usize)>,
    /// Per message, its fused class if scored.
    pub truth: Vec<Option<usize>>,
    /// Per message, the decision of every track's latest evidence, no filter.
    pub per_frame: Vec<usize>,
    /// Per message, the filter's decision.
    pub filtered: Vec<usize>,
    /// Per message, the time since the previous one and its weighted evidence (what
    /// smoothing needs).
    pub steps: Vec<(f64, Vec<f64>)>,
}

/// The number of fused classes of `tracks` (1 when no track has a frame).
pub fn classes_of(tracks: &[Track]) -> usize {
    tracks
        .iter()
        .flat_map(|t| t.lls.first())
        .map(Vec::len)
        .next()
        .unwrap_or(1)
}

/// The messages of `tracks` in time order: (track, frame), ties to the lower track.
pub fn merge(tracks: &[Track]) -> Vec<(usize, usize)> {
    let mut events: Vec<(usize, usize)> = tracks
        .iter()
        .enumerate()
        .flat_map(|(s, t)| (0..t.len()).map(move |i| (s, i)))
        .collect();
    events.sort_by(|a, b| {
        tracks[a.0].times[a.1]
            .total_cmp(&tracks[b.0].times[b.1])
            .then(a.0.cmp(&b.0))
            .then(a.1.cmp(&b.1))
    });
    events
}

/// Fuses one run of `tracks` (one track per model, same order as `weights`) from a uniform
/// prior, predicting over `transitions` between messages, each model's frames counted as
/// its `weighting` says (missing ones uniform).
pub fn fuse(
    tracks: &[Track],
    weights: &[f64],
    transitions: &Transitions,
    weighting: &[FrameWeighting],
) -> Result<FusedRun> {
    if tracks.len() != weights.len() {
        return Err(Error::InvalidData(format!(
            "{} tracks for {} weights",
            tracks.len(),
            weights.len()
        )));
    }
    let mut filter = FusionFilter::with_transitions(weights.to_vec(), transitions.clone())?
        .with_weighting(weighting);
    let events = merge(tracks);
    let mut run = FusedRun {
        truth: Vec::with_capacity(events.len()),
        per_frame: Vec::with_capacity(events.len()),
        filtered: Vec::with_capacity(events.len()),
        steps: Vec::with_capacity(events.len()),
        events: Vec::new(),
    };
    for &(s, i) in &events {
        let t = &tracks[s];
        let step = filter.push(s, t.times[i], &t.lls[i])?;
        run.truth.push(t.truth[i]);
        run.per_frame.push(step.per_frame);
        run.filtered.push(step.filtered);
        run.steps.push((step.dt, step.evidence));
    }
    run.events = events;
    Ok(run)
}

/// A fused run decided offline over the same `transitions`: forward-backward marginals' and
/// Viterbi's classes, per message.
pub fn smooth(run: &FusedRun, transitions: &Transitions) -> Result<(Vec<usize>, Vec<usize>)> {
    let dts: Vec<f64> = run.steps.iter().map(|s| s.0).collect();
    let lls: Vec<Vec<f64>> = run.steps.iter().map(|s| s.1.clone()).collect();
    let marginals = forward_backward_timed(transitions, &dts, &lls)?;
    Ok((
        marginals.iter().map(|m| arg_max(m)).collect(),
        viterbi_timed(transitions, &dts, &lls)?,
    ))
}

/// Transitions learned from the labelled timelines of `runs` (every message of a run, all
/// tracks merged in time order, with its fused class), smoothed towards the sticky model of
/// `prior_rate` ([`Transitions::estimate`]).
pub fn estimate_transitions(
    runs: &[Vec<Track>],
    classes: usize,
    prior_rate: f64,
) -> Result<Transitions> {
    let timelines: Vec<Vec<(f64, Option<usize>)>> = runs
        .iter()
        .map(|tracks| {
            merge(tracks)
                .into_iter()
                .map(|(s, i)| (tracks[s].times[i], tracks[s].truth[i]))
                .collect()
        })
        .collect();
    Transitions::estimate(&timelines, classes, prior_rate)
}

/// Counts of `decisions` against `run`'s truth, on the messages `keep` accepts (by track).
pub fn score(
    classes: &ClassSet,
    run: &FusedRun,
    decisions: &[usize],
    keep: impl Fn(usize) -> bool,
) -> Confusion {
    let mut c = Confusion::new(classes.clone());
    for ((&(s, _), t), &d) in run.events.iter().zip(&run.truth).zip(decisions) {
        if let (true, Some(t)) = (keep(s), *t) {
            c.add(t, d);
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    fn track(times: &[f64], lls: &[[f64; 2]], truth: &[usize]) -> Track {
        Track {
            times: times.to_vec(),
            lls: lls.iter().map(|r| r.to_vec()).collect(),
            truth: truth.iter().map(|&t| Some(t)).collect(),
        }
    }

    #[test]
    fn messages_merge_in_time_order_and_per_frame_sums_each_sensors_latest() {
        // Camera at 5 Hz, laser at 10 Hz; truth class 0 then 1.
        let cam = track(
            &[0.0, 0.2, 0.4],
            &[[-1.0, -1.5], [-2.0, -1.0], [-1.0, -1.2]],
            &[0, 0, 1],
        );
        let laser = track(
            &[0.0, 0.1, 0.2, 0.3, 0.4],
            &[
                [-1.5, -1.0],
                [-1.0, -1.8],
                [-1.0, -3.0],
                [-1.2, -1.0],
                [-3.0, -1.0],
            ],
            &[0, 0, 0, 1, 1],
        );
        let tracks = [cam, laser];
        let events = merge(&tracks);
        assert_eq!(
            events,
            vec![
                (0, 0),
                (1, 0),
                (1, 1),
                (0, 1),
                (1, 2),
                (1, 3),
                (0, 2),
                (1, 4)
            ]
        );
        let sticky = Transitions::sticky(0.5, 2).unwrap();
        let run = fuse(&tracks, &[1.0, 1.0], &sticky, &[]).unwrap();
        assert_eq!(run.events, events);
        assert_eq!(run.truth.len(), 8);
        // The per-frame decision at (0,1): camera [-2,-1] + laser's latest [-1,-1.8] -> 1;
        // at the laser's next scan [-1,-3] + the camera's [-2,-1]: [-3,-4] -> 0.
        assert_eq!((run.per_frame[3], run.per_frame[4]), (1, 0));
        let (marginal, path) = smooth(&run, &sticky).unwrap();
        assert_eq!((marginal.len(), path.len()), (8, 8));
        let classes = ClassSet::new(vec!["a".into(), "b".into()]).unwrap();
        let camera_only = score(&classes, &run, &run.per_frame, |s| s == 0);
        assert_eq!(camera_only.total(), 3);
        assert!(fuse(&tracks, &[1.0], &sticky, &[]).is_err());
        let flat = fuse(&tracks, &[1.0, 1.0], &sticky, &[FrameWeighting::Entropy; 2]).unwrap();
        assert_eq!(flat.events, run.events);
        let learned = estimate_transitions(&[tracks.to_vec()], 2, 0.1).unwrap();
        assert!(learned.leave_rate[0] > 0.0 && learned.jump[0][1] == 1.0);
    }

    #[test]
    fn class_maps_rename_and_intersect() {
        let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        let camera = names(&["bathroom", "bedroom", "entrance_hall", "kitchen"]);
        let laser = names(&["living_room", "corridor", "bathroom", "bedroom"]);
        let map = vec![("entrance_hall".to_string(), "corridor".to_string())];
        let f = FusedClasses::of_names(&[camera.clone(), laser.clone()], &map).unwrap();
        assert_eq!(
            f.classes.names(),
            &names(&["bathroom", "bedroom", "corridor"])[..]
        );
        assert_eq!(f.columns, vec![vec![0, 1, 2], vec![2, 3, 1]]);
        assert_eq!(f.class_of("entrance_hall"), Some(2));
        assert_eq!(f.class_of("corridor"), Some(2));
        assert_eq!(f.class_of("kitchen"), None);
        let e = FusedClasses::of_names(&[names(&["a"]), names(&["b"])], &[]).unwrap_err();
        assert!(e.to_string().contains("share no class"), "{e}");
        assert!(FusedClasses::of_names(&[], &[]).is_err());
    }
}
