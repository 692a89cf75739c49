//! The demo: the whole VPC pipeline on a synthetic world the project draws itself, and the
//! laser pipeline on apartments it draws itself ([`run_laser`]).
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

pub(crate) fn write_pgm(path: &Path, img: &GrayImage) -> Result<()> {
    let mut bytes = format!("P5\n{} {}\n255\n", img.width(), img.height()).into_bytes();
    bytes.extend_from_slice(img.as_slice());
    write_atomic(path, &bytes)
}

/// The timeline's three tracks, empty.
fn empty_tracks() -> [Track; 3] {
    ["ground truth", "filtered", "unfiltered"].map(|name| Track {
        name: name.into(),
        labels: Vec::new(),
    })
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
    let mut tracks = empty_tracks();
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

/// Laser demo settings.
#[derive(Clone, Debug)]
pub struct LaserDemoParams {
    /// Seed of the apartments, the walks and training. By default, 2013.
    pub seed: u64,
    /// Apartments whose rooms are toured for training. By default, 12.
    pub train_apartments: usize,
    /// Rooms visited by the test tour (through open doors, in an apartment not trained on).
    /// By default, 12.
    pub visits: usize,
    /// Train on every n-th scan. By default, 3.
    pub stride: usize,
}

impl Default for LaserDemoParams {
    fn default() -> Self {
        LaserDemoParams {
            seed: 2013,
            train_apartments: 12,
            visits: 12,
            stride: 3,
        }
    }
}

fn generated_world(seed: u64) -> Result<placekit_laser::world::World> {
    use placekit_laser::world::floorplan::{build, FloorplanParams, FurnitureParams};
    let p = FloorplanParams {
        scale: Some(1.0),
        furniture: FurnitureParams {
            per_room: 2,
            seed,
            ..FurnitureParams::default()
        },
        ..FloorplanParams::default()
    };
    build(
        &placekit_laser::world::generated::apartment(seed),
        &format!("apartment {seed}"),
        &p,
    )
}

/// The laser demo: Mozos et al.'s features and boosted stumps trained on room tours of
/// generated apartments (Hokuyo URG-04LX; doors open, as on the test walk),
/// then a walk through the rooms of another apartment, scan by scan, with and without the
/// Bayesian filter. With an output folder it writes the model (`laser.placekit`), the tour
/// as DR rows (`laser-tour.txt`), its timeline (`laser-timeline.png`) and the map of
/// predicted categories (`laser-map.png`).
pub fn run_laser(
    params: &LaserDemoParams,
    out: Option<&Path>,
    progress: &dyn Progress,
) -> Result<DemoReport> {
    use placekit_laser::sensor::SensorModel;
    use placekit_laser::simulate::{simulate_rooms, RoomsParams, NO_ROOM};
    use placekit_laser::tour::{cross_room_tour, TourParams};
    let sensor = SensorModel::hokuyo_urg04lx();
    let classes = placekit_core::ClassSet::new(
        placekit_laser::world::generated::CATEGORIES
            .iter()
            .map(|s| s.to_string())
            .collect(),
    )?;
    progress.stage("touring the training apartments", params.train_apartments);
    let mut scans = Vec::new();
    let mut labels = Vec::new();
    for a in 0..params.train_apartments {
        let seed = placekit_core::SplitMix64::derive(params.seed, a as u64).next_u64();
        let mut world = generated_world(seed)?;
        let rp = RoomsParams {
            sensor: sensor.clone(),
            tour: TourParams {
                seed,
                doors_open: true,
                ..TourParams::default()
            },
            ..RoomsParams::default()
        };
        for room in simulate_rooms(&mut world, &rp)?.0 {
            let c = classes.index_of(&room.category).ok_or_else(|| {
                Error::InvalidData(format!("unexpected room `{}`", room.category))
            })?;
            for row in room.rows.into_iter().step_by(params.stride.max(1)) {
                scans.push(row.scan);
                labels.push(c);
            }
        }
        progress.advance(1);
    }
    let refs: Vec<&placekit_laser::Scan> = scans.iter().collect();
    let model = Model::train_scans(
        &TrainParams::mozos_adaboost(),
        classes.clone(),
        &refs,
        &labels,
        progress,
    )?;
    let mut world = generated_world(params.seed ^ 0xDE40)?;
    let tour = cross_room_tour(
        &mut world,
        &sensor,
        &TourParams {
            seed: params.seed,
            ..TourParams::default()
        },
        params.visits,
    )?;
    progress.stage("running the laser tour", tour.len());
    let mut stream = model.stream()?;
    let mut filtered = Confusion::new(classes.clone());
    let mut unfiltered = Confusion::new(classes.clone());
    let mut tracks = empty_tracks();
    let mut map = placekit_eval::plot::PoseMap::default();
    for step in &tour {
        let o = stream.push_scan(&step.scan)?;
        let truth = step.label.as_deref().and_then(|l| classes.index_of(l));
        if let Some(t) = truth {
            filtered.add(t, o.filtered);
            unfiltered.add(t, o.predicted);
        }
        tracks[0].labels.push(truth);
        tracks[1].labels.push(Some(o.filtered));
        tracks[2].labels.push(Some(o.predicted));
        if let Some(p) = step.scan.pose {
            map.poses.push((p.x, p.y, Some(o.filtered)));
        }
        progress.advance(1);
    }
    if let Some(dir) = out {
        mkdir(dir)?;
        crate::model_file::save(&model, &dir.join("laser.placekit"))?;
        let rows: Vec<placekit_laser::io::dr::DrRow> = tour
            .iter()
            .map(|s| placekit_laser::io::dr::DrRow {
                scan: s.scan.clone(),
                room: s.label.clone().unwrap_or_else(|| NO_ROOM.into()),
            })
            .collect();
        placekit_laser::io::dr::write(&dir.join("laser-tour.txt"), &rows)?;
        timeline(
            &dir.join("laser-timeline.png"),
            classes.names(),
            &tracks,
            "placekit laser demo (generated apartment): ground truth, filtered and unfiltered",
        )?;
        for j in 0..world.height() {
            for i in 0..world.width() {
                if world.is_blocked(i, j) {
                    map.background.push(world.cell_centre(i, j));
                }
            }
        }
        placekit_eval::plot::pose_map(
            &dir.join("laser-map.png"),
            classes.names(),
            &map,
            "laser demo: category at every pose (with the Bayesian filter)",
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
    fn laser_demo_learns_the_generated_rooms() {
        let d = tempfile::tempdir().unwrap();
        let r = run_laser(&LaserDemoParams::default(), Some(d.path()), &NoProgress).unwrap();
        // Four categories: chance is 25 %.
        // Measured 65 % single scans, 71 % with the filter (seed 2013).
        assert!(
            r.unfiltered.mean_class_accuracy > 0.5,
            "{}",
            r.unfiltered.table()
        );
        assert!(
            r.filtered.mean_class_accuracy > r.unfiltered.mean_class_accuracy,
            "{}\n{}",
            r.unfiltered.table(),
            r.filtered.table()
        );
        let tour = placekit_eval::dataset::ScanSet::from_dr_file(
            &d.path().join("laser-tour.txt"),
            placekit_laser::io::ReadOptions::default(),
        )
        .unwrap();
        assert_eq!(tour.len(), r.tour_frames);
        assert!(d.path().join("laser-map.png").is_file());
        let m = crate::model_file::load(&d.path().join("laser.placekit")).unwrap();
        assert_eq!(m, r.model);
    }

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
