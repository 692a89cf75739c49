//! The laser side of the commands: training, evaluation and classification on scans (CARMEN
//! logs, DR files and folders), the exploratory and single-shot protocols, simulation and the
//! comparison of protocol reports. Everything after reading the scans is the library's and
//! the same as for images.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use placekit::eval::dataset::ScanSet;
use placekit::eval::plot::{pose_map, timeline, PoseMap};
use placekit::eval::report::Section;
use placekit::experiment::{run_scans, train_scan_set, train_scans_configured, SequenceRun};
use placekit::exploratory::{
    exploratory, scored_classes, ExploratoryParams, ExploratoryReport, RoomDecision, DR_CATEGORIES,
};
use placekit::laser::io::carmen::CarmenOptions;
use placekit::laser::io::dr::{self, DrRow};
use placekit::laser::sensor::SensorModel;
use placekit::laser::simulate::{random_poses, simulate_rooms, RoomsParams, NO_ROOM};
use placekit::laser::tour::{cross_room_tour, TourParams};
use placekit::laser::world::{floorplan, labelled_map, World};
use placekit::{model_file, summary, Model, Progress, TrainParams};

use crate::args::*;
use crate::config::apply_temporal;
use crate::inputs::{read_all, read_scans, selected};
use crate::output::tracks;
use crate::output::{print_run_reports, write_json, FrameWriter};
use crate::progress::Bars;
use crate::usage::usage;

/// `learn-parts`.
pub fn learn_parts(c: LearnPartsCmd, bars: &Bars) -> Result<()> {
    use placekit::laser::shop::{LibraryParams, PartLibrary};
    if !(2..=6).contains(&c.layers) {
        return Err(usage("--layers: 2 to 6"));
    }
    let set = read_scans(&c.laser.laser_log, &c.laser.labels, &c.laser)?;
    let stride = match c.max_scans {
        Some(m) if m > 0 => set.len().div_ceil(m).max(c.laser.scan_stride.max(1)),
        _ => c.laser.scan_stride.max(1),
    };
    let scans: Vec<&placekit::laser::Scan> = set.scans.iter().step_by(stride).collect();
    let mut params = LibraryParams::up_to(c.layers, c.layer3_parts);
    params.layers[0].parts = c.layer2_parts;
    params.image.resolution = c.resolution;
    params.image.extent = c
        .extent
        .unwrap_or(placekit::laser::shop::image::ImageParams::for_range(c.long_range).extent);
    bars.stage("learning the part library", 1);
    let lib = PartLibrary::learn(&scans, &params)?;
    bars.finish();
    placekit::part_library_file::write(&c.out, &lib)?;
    outln!(
        "learned a part library from {} scans: parts per layer {:?} (layers 1 to {}); wrote {}",
        scans.len(),
        lib.sizes(),
        lib.top(),
        c.out.display()
    );
    if let Some(p) = &c.picture {
        placekit::eval::parts_figure::library_figure(p, &lib)?;
        outln!("drew the library to {}", p.display());
    }
    Ok(())
}

/// The configuration with the laser defaults, and its parameters with the decision list's
/// class order resolved.
fn laser_params(
    m: &ModelArgs,
    classes: &placekit::core::ClassSet,
) -> Result<(placekit::config::TrainConfig, TrainParams)> {
    Ok(m.config()?.laser_params(classes)?)
}

/// Scans per class, as `name count` pairs.
fn scan_counts(set: &ScanSet, classes: &placekit::core::ClassSet) -> String {
    let (_, labels) = set.labelled(classes);
    classes
        .names()
        .iter()
        .enumerate()
        .map(|(c, n)| format!("{n} {}", labels.iter().filter(|&&l| l == c).count()))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `train --laser-log ...`.
pub fn train(c: TrainCmd, bars: &Bars) -> Result<()> {
    let set = read_scans(&c.laser.laser_log, &c.laser.labels, &c.laser)?;
    let classes = set.classes(c.classes.classes.as_deref())?;
    let model = train_scans_configured(
        &c.model.config()?,
        &set,
        &classes,
        c.laser.scan_stride,
        bars,
    )?;
    model_file::save(&model, &c.out)?;
    bars.finish();
    outln!(
        "trained on the scans of {} recording(s) ({}; every {}th); {}; {}; {}; wrote {}",
        set.groups.len(),
        scan_counts(&set, &classes),
        c.laser.scan_stride.max(1),
        model.descriptor().summary(),
        summary::codebook(&model),
        summary::classifier(&model),
        c.out.display()
    );
    Ok(())
}

/// The pose map of a run: the scans' end points in grey, each pose coloured by its decision.
fn draw_map(
    path: &Path,
    model: &Model,
    set: &ScanSet,
    run: &SequenceRun,
    filtered: bool,
) -> Result<()> {
    let mut map = PoseMap::default();
    for (s, o) in set.scans.iter().zip(&run.outputs) {
        let Some(p) = s.pose else {
            return Err(usage("--map needs a pose for every scan"));
        };
        map.poses.push((
            p.x,
            p.y,
            Some(if filtered { o.filtered } else { o.predicted }),
        ));
    }
    // Every 10th scan's end points are enough to draw the walls.
    for s in set.scans.iter().step_by(10) {
        let p = s.pose.unwrap_or_default();
        let (c, si) = (p.theta.cos(), p.theta.sin());
        for (x, y) in s.points() {
            let (x, y) = (x as f64, y as f64);
            if x * x + y * y < 30.0 * 30.0 {
                map.background
                    .push((p.x + c * x - si * y, p.y + si * x + c * y));
            }
        }
    }
    let title = format!(
        "predicted category at every scan pose ({})",
        if filtered {
            "with temporal integration"
        } else {
            "single scans"
        }
    );
    pose_map(path, model.classes().names(), &map, &title)?;
    Ok(())
}

/// Prints a run's two reports and writes its plots and JSON.
fn report_run(model: &Model, set: &ScanSet, run: &SequenceRun, c: &EvalCmd) -> Result<()> {
    let (f, u) = (run.filtered.report(), run.unfiltered.report());
    outln!("{} scored scans", u.frames);
    let integrated = format!("with temporal integration ({}):", temporal_name(model));
    print_run_reports(
        ("single scans (no temporal integration):", &u),
        (&integrated, &f),
        c.confusion.then_some(("confusion (single scans):\n", &u)),
        c,
    )?;
    const TITLE: &str = "laser scans: ground truth and predictions";
    if let Some(p) = &c.plot {
        timeline(
            p,
            model.classes().names(),
            &tracks(Some(&run.truth), &run.outputs),
            TITLE,
        )?;
    }
    c.record.section(|| Section::Timeline {
        heading: TITLE.into(),
        classes: model.classes().names().to_vec(),
        tracks: tracks(Some(&run.truth), &run.outputs),
    });
    if let Some(p) = &c.map {
        draw_map(p, model, set, run, false)?;
    }
    Ok(())
}

fn temporal_name(model: &Model) -> String {
    match model.temporal() {
        placekit::TemporalModel::None => "none".into(),
        placekit::TemporalModel::BayesFilter(b) => {
            format!("Bayesian filter, p_stay = {}", b.p_stay)
        }
        placekit::TemporalModel::Window(w) => format!(
            "window of {} scans",
            w.length
                .map(|l| l.to_string())
                .unwrap_or_else(|| "all".into())
        ),
    }
}

/// `eval` with laser data: a model on scans, or the exploratory and single-shot protocols.
pub fn eval(c: EvalCmd, bars: &Bars) -> Result<()> {
    if c.laser.laser_log.is_empty() {
        return Err(usage("this protocol reads laser scans: give --laser-log"));
    }
    let scored = c.classes.classes.as_deref();
    match c.protocol {
        Some(ProtocolArg::Exploratory) => {
            let set = read_scans(&c.laser.laser_log, &c.laser.labels, &c.laser)?;
            let classes = scored_classes(&set, c.classes.classes.as_deref())?;
            let (config, params) = laser_params(&c.train, &classes)?;
            c.record.protocol_config(&config)?;
            let decision = c.room_decision;
            let ep = ExploratoryParams {
                trials: c.trials,
                train_fraction: c.train_fraction,
                decision,
                train_stride: c.laser.scan_stride,
                seed: c.train.seed,
            };
            let report = exploratory(&params, &set, &classes, &ep, bars)?;
            bars.finish();
            outln!(
                "exploratory room categorization: {} rooms ({}), room decided by {}",
                report.rooms_per_class.iter().sum::<usize>(),
                classes
                    .names()
                    .iter()
                    .zip(&report.rooms_per_class)
                    .map(|(n, k)| format!("{n} {k}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                match decision {
                    RoomDecision::Summary => "the mean and sd of its scans' descriptors",
                    RoomDecision::MajorityVote => "a majority vote of its scans",
                }
            );
            outln!("classifier: {}", summary::training_params(&params));
            out!("{}", report.table());
            if let Some(j) = &c.json {
                write_json(j, &report)?;
            }
            c.record.section(|| Section::Text {
                heading: format!("exploratory room categorization over {} trials", c.trials),
                text: report.table(),
            });
            Ok(())
        }
        Some(ProtocolArg::SingleShot) => {
            let all = read_all(&c.laser.laser_log, &c.laser.labels, &c.laser)?;
            let test = if !c.test_laser_log.is_empty() {
                read_all(&c.test_laser_log, &c.test_labels, &c.laser)?
            } else if let Some(s) = &c.laser.split {
                s.part(&all, c.laser.part.other())?
            } else {
                return Err(usage(
                    "single-shot needs --test-laser-log, or --split to test on the other part",
                ));
            };
            let train = selected(all, &c.laser)?;
            let classes = train.classes(c.classes.classes.as_deref())?;
            let (config, params) = laser_params(&c.train, &classes)?;
            c.record.protocol_config(&config)?;
            let mut model = train_scan_set(&params, &train, &classes, c.laser.scan_stride, bars)?;
            apply_temporal(&mut model, &c.train.temporal)?;
            let run = run_scans(&model, &test, scored, bars)?;
            bars.finish();
            outln!(
                "trained on {} scans (every {}th of the labelled {}), tested on {} scans; {}",
                train
                    .labelled(&classes)
                    .0
                    .len()
                    .div_ceil(c.laser.scan_stride.max(1)),
                c.laser.scan_stride.max(1),
                scan_counts(&train, &classes),
                test.len(),
                summary::classifier(&model)
            );
            report_run(&model, &test, &run, &c)
        }
        _ => {
            let model_path = c.model.as_ref().ok_or_else(|| {
                usage("eval --laser-log needs --model (or --protocol single-shot / exploratory)")
            })?;
            let mut model = model_file::load(model_path)?;
            apply_temporal(&mut model, &c.train.temporal)?;
            c.record.model_file(model_path, &model)?;
            let set = read_scans(&c.laser.laser_log, &c.laser.labels, &c.laser)?;
            if !c.sweep_window.is_empty() {
                let scans: Vec<&placekit::laser::Scan> = set.scans.iter().collect();
                let lls = placekit::experiment::scan_log_likelihoods(&model, &scans, bars)?;
                bars.finish();
                return crate::output::sweep_sequences(
                    &model,
                    &c,
                    vec![(set.to_sequence(), lls)],
                    bars,
                );
            }
            let run = run_scans(&model, &set, scored, bars)?;
            bars.finish();
            report_run(&model, &set, &run, &c)
        }
    }
}

/// `classify --laser-log`: one line per scan, frame by frame through the stream.
pub fn classify(model: &Model, c: &ClassifyCmd, bars: &Bars) -> Result<()> {
    let set = read_scans(&c.laser.laser_log, &c.laser.labels, &c.laser)?;
    let run = run_scans(model, &set, None, bars)?;
    bars.finish();
    let stdout = std::io::stdout();
    let mut writer = FrameWriter::new(
        std::io::BufWriter::new(stdout.lock()),
        c.format,
        model.classes().clone(),
    )?;
    for (i, (s, o)) in set.scans.iter().zip(&run.outputs).enumerate() {
        let name = PathBuf::from(format!("{}#t={}", set.groups[set.group[i]], s.timestamp));
        writer.write(i, &name, set.labels[i].as_deref(), o)?;
    }
    writer.flush()?;
    if let Some(p) = &c.plot {
        let labelled = set.labels.iter().any(Option::is_some);
        timeline(
            p,
            model.classes().names(),
            &tracks(labelled.then_some(run.truth.as_slice()), &run.outputs),
            "placekit classify (laser)",
        )?;
    }
    if let Some(p) = &c.map {
        draw_map(p, model, &set, &run, true)?;
    }
    Ok(())
}

/// `describe --laser-log`: the features of every scan, CSV with a header.
pub fn describe(c: &DescribeCmd) -> Result<()> {
    let set = read_scans(&c.laser.laser_log, &c.laser.labels, &c.laser)?;
    let mut d = c.descriptor.clone();
    d.descriptor
        .get_or_insert(placekit::spec::DescriptorChoice::Mozos);
    let descriptor = match &c.model {
        Some(m) => model_file::load(m)?.descriptor().clone(),
        None => d.descriptor()?,
    };
    if let placekit::Descriptor::Hoc {
        params, library, ..
    } = &descriptor
    {
        let Some(path) = &c.picture else {
            let names: Vec<String> = (0..params.len(library))
                .map(|k| format!("hoc{k}"))
                .collect();
            return write_feature_rows(&set, &names, |s| {
                placekit::laser::hoc::describe(library, params, s)
            });
        };
        let scan = set
            .scans
            .get(c.scan)
            .ok_or_else(|| usage(format!("--scan {}: there are {} scans", c.scan, set.len())))?;
        let layer = params.layer.max(1);
        let parts = library.infer(scan, layer)?;
        let extent = if params.long_range { 10.0 } else { 5.6 };
        let title = format!("layer {layer}: {} parts in scan {}", parts.len(), c.scan);
        placekit::eval::parts_figure::scan_parts_figure(
            path, library, scan, &parts, extent, &title,
        )?;
        outln!("{title}; drew {}", path.display());
        return Ok(());
    }
    let placekit::Descriptor::Mozos { features, .. } = &descriptor else {
        return Err(usage(
            "describe --laser-log prints laser features: use --descriptor mozos or hoc",
        ));
    };
    write_feature_rows(&set, &features.names(), |s| features.describe(s))
}

/// One CSV row per scan, `scan,time,label,` then its features, under a header.
fn write_feature_rows<N: AsRef<str>, V: IntoIterator<Item = f32>>(
    set: &ScanSet,
    names: &[N],
    describe: impl Fn(&placekit::laser::scan::Scan) -> placekit::core::Result<V>,
) -> Result<()> {
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let names: Vec<&str> = names.iter().map(|n| n.as_ref()).collect();
    writeln!(out, "scan,time,label,{}", names.join(","))?;
    for (i, s) in set.scans.iter().enumerate() {
        let v = describe(s).with_context(|| format!("scan {i} of {}", set.groups[set.group[i]]))?;
        write!(
            out,
            "{i},{},{}",
            s.timestamp,
            set.labels[i].as_deref().unwrap_or("")
        )?;
        for x in v {
            write!(out, ",{x}")?;
        }
        writeln!(out)?;
    }
    out.flush()?;
    Ok(())
}

/// Plan files under the given paths (folders searched recursively, sorted).
fn plan_files(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> Result<()> {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
            .with_context(|| format!("{}", dir.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                walk(&p, out)?;
            } else if p.extension().is_some_and(|e| e == "txt") {
                out.push(p);
            }
        }
        Ok(())
    }
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            walk(p, &mut out)?;
        } else {
            out.push(p.clone());
        }
    }
    Ok(out)
}

/// A file-name-safe id of a plan: its path below the common folder, `/` as `-`.
fn plan_id(p: &Path, roots: &[PathBuf]) -> String {
    let rel = roots
        .iter()
        .filter(|r| r.is_dir())
        .find_map(|r| p.strip_prefix(r).ok())
        .unwrap_or(p);
    rel.with_extension("")
        .to_string_lossy()
        .replace(['/', '\\'], "-")
}

/// `simulate`.
pub fn simulate(c: SimulateCmd, bars: &Bars) -> Result<()> {
    use rayon::prelude::*;
    let mut sensor = SensorModel::by_name(&c.sensor)?;
    if let Some(n) = c.noise {
        sensor.noise_sd = n;
    }
    if let Some(d) = c.dropout {
        sensor.dropout = d;
    }
    if let Some(p) = &c.geometry_from {
        let set = ScanSet::read(p, None, CarmenOptions::default())?;
        let first = set.scans.first().ok_or_else(|| {
            usage(format!(
                "{}: no scans to take the geometry from",
                p.display()
            ))
        })?;
        sensor.geometry = *first.geometry();
        sensor.name = format!("{} with the geometry of {}", sensor.name, p.display());
    }
    sensor.check()?;
    let kinds = [
        !c.plans.is_empty(),
        !c.map.is_empty(),
        c.generated.is_some(),
    ];
    if kinds.iter().filter(|&&k| k).count() != 1 {
        return Err(usage(
            "give one of --plans (R2V floor plans), --map (labelled maps) or --generated N",
        ));
    }
    std::fs::create_dir_all(&c.out).with_context(|| format!("{}", c.out.display()))?;
    let ext = if c.gzip { "txt.gz" } else { "txt" };
    let tour = TourParams {
        radius: c.radius,
        scans: c.scans.filter(|_| c.tour == SimTour::Rooms),
        doors_open: c.doors_open,
        seed: c.seed,
        ..TourParams::default()
    };
    // Worlds, in order: plans (after --skip, up to --limit), maps, or generated apartments
    // (named by number).
    let sources: Vec<PathBuf> = if let Some(n) = c.generated {
        (c.skip..c.skip + n)
            .map(|k| PathBuf::from(format!("apartment-{k}")))
            .collect()
    } else if c.plans.is_empty() {
        c.map.clone()
    } else {
        let all = plan_files(&c.plans)?;
        all.into_iter()
            .skip(c.skip)
            .take(c.limit.unwrap_or(usize::MAX))
            .collect()
    };
    if sources.is_empty() {
        return Err(usage("no floor plans or maps found"));
    }
    let plan_params = floorplan::FloorplanParams {
        door_width: c.door_width,
        icons: !c.no_icons,
        furniture: floorplan::FurnitureParams {
            per_room: c.furniture,
            seed: c.seed,
            ..Default::default()
        },
        ..Default::default()
    };
    let categories: Vec<String> = if c.categories.is_empty() {
        DR_CATEGORIES.iter().map(|s| s.to_string()).collect()
    } else {
        c.categories.clone()
    };
    bars.stage("simulating", sources.len());
    let results: Vec<Result<(usize, usize, Vec<String>)>> = sources
        .par_iter()
        .enumerate()
        .map(|(i, src)| -> Result<(usize, usize, Vec<String>)> {
            let seed = placekit::core::SplitMix64::derive(c.seed, i as u64).next_u64();
            let (mut world, id): (World, String) = if c.generated.is_some() {
                let k = c.skip + i;
                let p = floorplan::FloorplanParams {
                    scale: Some(1.0),
                    furniture: floorplan::FurnitureParams {
                        seed,
                        ..plan_params.furniture.clone()
                    },
                    ..plan_params.clone()
                };
                let rows = placekit::laser::world::generated::apartment(k as u64);
                (
                    floorplan::build(&rows, &format!("apartment {k}"), &p)?,
                    format!("apartment-{k}"),
                )
            } else if c.plans.is_empty() {
                let w = labelled_map::load(src, c.map_resolution)?;
                let id = src
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default();
                (w, id)
            } else {
                let p = floorplan::FloorplanParams {
                    furniture: floorplan::FurnitureParams {
                        seed,
                        ..plan_params.furniture.clone()
                    },
                    ..plan_params.clone()
                };
                match floorplan::load(src, &p) {
                    Ok(w) => (w, plan_id(src, &c.plans)),
                    Err(e) => {
                        bars.advance(1);
                        return Ok((0, 0, vec![format!("{}: {e}", src.display())]));
                    }
                }
            };
            let mut notes: Vec<String> = world
                .dropped
                .iter()
                .map(|(l, why)| format!("{id}: {l} dropped: {why}"))
                .collect();
            let (files, scans) = match c.tour {
                SimTour::Rooms => {
                    let params = RoomsParams {
                        categories: categories.clone(),
                        sensor: sensor.clone(),
                        tour: TourParams {
                            seed,
                            ..tour.clone()
                        },
                        ..RoomsParams::default()
                    };
                    let (rooms, skipped) = simulate_rooms(&mut world, &params)?;
                    notes.extend(skipped.into_iter().map(|s| format!("{id}: {s}")));
                    let mut n = 0;
                    for r in &rooms {
                        let dir = c.out.join(&r.category);
                        std::fs::create_dir_all(&dir)
                            .with_context(|| format!("{}", dir.display()))?;
                        let name = format!("{id}-{}.{ext}", r.region.replace('#', ""));
                        dr::write(&dir.join(name), &r.rows)?;
                        n += r.rows.len();
                    }
                    (rooms.len(), n)
                }
                SimTour::CrossRoom => {
                    let steps = match cross_room_tour(
                        &mut world,
                        &sensor,
                        &TourParams {
                            seed,
                            ..tour.clone()
                        },
                        c.visits,
                    ) {
                        Ok(s) => s,
                        Err(placekit::core::Error::InvalidData(m)) => {
                            bars.advance(1);
                            notes.push(format!("{id}: no tour: {m}"));
                            return Ok((0, 0, notes));
                        }
                        Err(e) => return Err(e.into()),
                    };
                    let rows: Vec<DrRow> = steps
                        .into_iter()
                        .map(|s| DrRow {
                            scan: s.scan,
                            room: s.label.unwrap_or_else(|| NO_ROOM.into()),
                        })
                        .collect();
                    dr::write(&c.out.join(format!("{id}.{ext}")), &rows)?;
                    (1, rows.len())
                }
                SimTour::RandomPoses => {
                    let rows =
                        random_poses(&mut world, &sensor, c.scans.unwrap_or(2000), c.radius, seed)?;
                    dr::write(&c.out.join(format!("{id}.{ext}")), &rows)?;
                    (1, rows.len())
                }
            };
            bars.advance(1);
            Ok((files, scans, notes))
        })
        .collect();
    bars.finish();
    let (mut files, mut scans, mut notes) = (0, 0, Vec::new());
    for r in results {
        let (f, s, n) = r?;
        files += f;
        scans += s;
        notes.extend(n);
    }
    crate::output::print_notes(notes.iter(), " notes");
    outln!(
        "simulated {} world(s) with the {} ({}): {files} file(s), {scans} scans in {}",
        sources.len(),
        sensor.name,
        sensor.geometry.summary(),
        c.out.display()
    );
    Ok(())
}

/// `compare`: means and paired t-tests between protocol reports.
pub fn compare(c: CompareCmd) -> Result<()> {
    let reports: Vec<ExploratoryReport> = c
        .reports
        .iter()
        .map(|p| -> Result<ExploratoryReport> {
            let text = std::fs::read_to_string(p).with_context(|| format!("{}", p.display()))?;
            serde_json::from_str(&text)
                .with_context(|| format!("{}: not an exploratory report", p.display()))
        })
        .collect::<Result<_>>()?;
    let first = &reports[0];
    for (p, r) in c.reports.iter().zip(&reports) {
        if r.trials.len() != first.trials.len() || r.seed != first.seed {
            return Err(usage(format!(
                "{}: {} trials with seed {}; {} has {} with seed {}: the t-test pairs the same trials",
                p.display(),
                r.trials.len(),
                r.seed,
                c.reports[0].display(),
                first.trials.len(),
                first.seed
            )));
        }
    }
    let name = |i: usize| {
        c.reports[i]
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    outln!(
        "{:<28} {:>18} {:>22}",
        "report",
        "accuracy (%)",
        "mean success rate (%)"
    );
    for (i, r) in reports.iter().enumerate() {
        outln!(
            "{:<28} {:>10.2} ± {:<5.2} {:>14.2} ± {:<5.2}",
            name(i),
            100.0 * r.accuracy.0,
            100.0 * r.accuracy.1,
            100.0 * r.mean_success_rate.0,
            100.0 * r.mean_success_rate.1
        );
    }
    outln!(
        "\npaired t-tests at alpha = {}: above the diagonal accuracy, below it mean success rate;",
        c.alpha
    );
    outln!("+ the two are statistically equivalent (null not rejected), - they differ");
    let n = reports.len();
    out!("{:<28}", "");
    for j in 0..n {
        out!(" {:>4}", j + 1);
    }
    outln!();
    for i in 0..n {
        out!("{:<28}", format!("{} {}", i + 1, name(i)));
        for j in 0..n {
            let cell = if i == j {
                ".".to_string()
            } else {
                let pick = |r: &ExploratoryReport| -> Vec<f64> {
                    r.trials
                        .iter()
                        .map(|t| {
                            if i < j {
                                t.accuracy
                            } else {
                                t.mean_success_rate
                            }
                        })
                        .collect()
                };
                let t =
                    placekit::eval::stats::paired_t_test(&pick(&reports[i]), &pick(&reports[j]))?;
                if t.rejects(c.alpha) { "-" } else { "+" }.to_string()
            };
            out!(" {cell:>4}");
        }
        outln!();
    }
    Ok(())
}
