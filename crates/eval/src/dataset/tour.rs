//! Virtual tours: a real room timeline filled with real photographs.
//!
//! The VPC videos are not available, but their frame-range labels are (and COLD's per-frame
//! room labels). A virtual tour keeps a real timeline (the order and lengths of room visits,
//! the transitions between them) and fills every frame with a photograph of the frame's
//! category drawn from a labelled image set (e.g. `rooms6/test`). Such a tour is easier than
//! real robot video, because each photograph is a well-framed, characteristic view; it tests
//! the temporal machinery on real images, not the difficulty of robot views.
//!
//! - A timeline label maps to an image class by an explicit map (e.g. COLD `KT` -> `kitchen`),
//!   else by name (case and punctuation ignored: `living_room` = `LivingRoom`); a mapped
//!   frame takes the class's name as its label.
//! - Frames whose label maps to no class (`transition`, `closet`, unlabelled) keep their label
//!   and are filled from the filler classes: by default every image class that no timeline
//!   label maps to (`entrance_hall` for rooms6), else all images. They stay unscored.
//! - Each drawn image is held for `dwell` consecutive frames of the same label (1 by default:
//!   every frame an independent draw); draws use a seeded generator.

use placekit_core::{Error, Result, SplitMix64};

use super::folder::ImageSet;
use super::sequence::{Frame, Sequence};

/// Tour settings.
#[derive(Clone, Debug, PartialEq)]
pub struct TourParams {
    /// Random seed for the image draws. By default, 0.
    pub seed: u64,
    /// Frames each drawn image is held for (at least 1). By default, 1.
    pub dwell: usize,
    /// Explicit timeline-label -> image-class pairs, tried before name matching.
    pub map: Vec<(String, String)>,
    /// Image classes used for unmapped frames. By default (empty), the classes no timeline
    /// label maps to, else all classes.
    pub filler: Vec<String>,
}

impl Default for TourParams {
    /// Seed 0, each image held for 1 frame, names matched, the default fillers.
    fn default() -> Self {
        TourParams {
            seed: 0,
            dwell: 1,
            map: Vec::new(),
            filler: Vec::new(),
        }
    }
}

impl TourParams {
    /// Checks the dwell: 1 to 10^6 frames (`--dwell 0` used to be read as 1, silently; issue
    /// 29).
    pub fn check(&self) -> Result<()> {
        placekit_core::check_count(
            "dwell",
            self.dwell,
            1_000_000,
            "0 frames: hold each image for at least 1 frame",
            "frames per drawn image",
        )
    }
}

/// Lower-case alphanumerics only: `Living_Room` -> `livingroom`.
pub fn normalise_name(s: &str) -> String {
    s.chars()
        .filter(|c| c.is_alphanumeric())
        .flat_map(char::to_lowercase)
        .collect()
}

/// Builds a tour over `timeline` with images from `images`.
pub fn build_tour(timeline: &Sequence, images: &ImageSet, params: &TourParams) -> Result<Sequence> {
    params.check()?;
    let classes = &images.classes;
    let resolve = |label: &str| -> Option<usize> {
        if let Some((_, to)) = params.map.iter().find(|(from, _)| from == label) {
            return classes.index_of(to);
        }
        let n = normalise_name(label);
        classes.names().iter().position(|c| normalise_name(c) == n)
    };
    for (from, to) in &params.map {
        if classes.index_of(to).is_none() {
            return Err(Error::param(
                "map",
                format!(
                    "`{from}={to}`: `{to}` is not an image class; classes are [{}]",
                    classes.names().join(", ")
                ),
            ));
        }
    }
    let mapped: Vec<Option<usize>> = timeline
        .frames
        .iter()
        .map(|f| f.label.as_deref().and_then(resolve))
        .collect();
    let mut pools: Vec<Vec<usize>> = vec![Vec::new(); classes.len()];
    for (i, it) in images.items.iter().enumerate() {
        pools[it.class].push(i);
    }
    let filler: Vec<usize> = if params.filler.is_empty() {
        let used: Vec<bool> = (0..classes.len())
            .map(|c| mapped.contains(&Some(c)))
            .collect();
        let unused: Vec<usize> = (0..images.items.len())
            .filter(|&i| !used[images.items[i].class])
            .collect();
        if unused.is_empty() {
            (0..images.items.len()).collect()
        } else {
            unused
        }
    } else {
        let mut v = Vec::new();
        for name in &params.filler {
            let c = classes
                .index_of(name)
                .ok_or_else(|| Error::param("filler", format!("`{name}` is not an image class")))?;
            v.extend(&pools[c]);
        }
        v
    };
    if filler.is_empty() {
        return Err(Error::InvalidData(
            "no images to fill unscored frames with".into(),
        ));
    }
    let dwell = params.dwell;
    let mut rng = SplitMix64::new(params.seed);
    let mut frames = Vec::with_capacity(timeline.frames.len());
    let mut held: Option<(Option<usize>, usize, usize)> = None; // (class, image, frames left)
    for (f, &m) in timeline.frames.iter().zip(&mapped) {
        let image = match held {
            Some((c, img, left)) if c == m && left > 0 && frames_same_segment(&frames, f) => {
                held = Some((c, img, left - 1));
                img
            }
            _ => {
                let pool = match m {
                    Some(c) => &pools[c],
                    None => &filler,
                };
                if pool.is_empty() {
                    return Err(Error::InvalidData(format!(
                        "image class `{}` has no images",
                        m.map(|c| classes.name(c)).unwrap_or("?")
                    )));
                }
                let img = pool[rng.below(pool.len())];
                held = Some((m, img, dwell - 1));
                img
            }
        };
        frames.push(Frame {
            path: Some(images.items[image].path.clone()),
            label: match m {
                Some(c) => Some(classes.name(c).to_string()),
                None => f.label.clone(),
            },
            segment: f.segment,
            time: f.time,
        });
    }
    Ok(Sequence { frames })
}

fn frames_same_segment(done: &[Frame], next: &Frame) -> bool {
    done.last().is_none_or(|l| l.segment == next.segment)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::folder::LabelledImage;
    use placekit_core::ClassSet;
    use std::path::PathBuf;

    fn set() -> ImageSet {
        let classes = ClassSet::new(vec![
            "bedroom".into(),
            "entrance_hall".into(),
            "living_room".into(),
        ])
        .unwrap();
        let items = (0..9)
            .map(|i| LabelledImage {
                path: PathBuf::from(format!("{}/{i}.jpg", classes.name(i % 3))),
                class: i % 3,
            })
            .collect();
        ImageSet { classes, items }
    }

    fn timeline(labels: &[Option<&str>]) -> Sequence {
        Sequence {
            frames: labels
                .iter()
                .map(|l| Frame {
                    path: None,
                    label: l.map(str::to_string),
                    segment: 0,
                    time: None,
                })
                .collect(),
        }
    }

    #[test]
    fn maps_by_name_fills_the_rest_and_keeps_their_labels() {
        let t = timeline(&[
            Some("LivingRoom"),
            Some("transition"),
            Some("bedroom"),
            None,
        ]);
        let tour = build_tour(&t, &set(), &TourParams::default()).unwrap();
        let labels: Vec<Option<&str>> = tour.frames.iter().map(|f| f.label.as_deref()).collect();
        assert_eq!(
            labels,
            vec![
                Some("living_room"),
                Some("transition"),
                Some("bedroom"),
                None
            ]
        );
        let dir = |i: usize| {
            tour.frames[i]
                .path
                .as_ref()
                .unwrap()
                .parent()
                .unwrap()
                .to_string_lossy()
                .into_owned()
        };
        assert_eq!(dir(0), "living_room");
        assert_eq!(dir(1), "entrance_hall");
        assert_eq!(dir(3), "entrance_hall");
    }

    #[test]
    fn explicit_map_dwell_and_seed() {
        let t = timeline(&[Some("KT"); 6]);
        let p = TourParams {
            map: vec![("KT".into(), "bedroom".into())],
            dwell: 3,
            seed: 9,
            ..TourParams::default()
        };
        let a = build_tour(&t, &set(), &p).unwrap();
        assert!(a
            .frames
            .iter()
            .all(|f| f.label.as_deref() == Some("bedroom")));
        assert_eq!(a.frames[0].path, a.frames[2].path);
        assert_eq!(a, build_tour(&t, &set(), &p).unwrap());
        let bad = TourParams {
            map: vec![("KT".into(), "kitchen".into())],
            ..TourParams::default()
        };
        assert!(build_tour(&t, &set(), &bad).is_err());
    }
}
