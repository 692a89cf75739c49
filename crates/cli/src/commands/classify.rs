//! `placekit classify`: one line per frame (files, folders, a sequence, a list on stdin, a
//! bag, the scans of a laser log), through the model's stream.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Result;
use placekit::eval::dataset::Sequence;
use placekit::eval::plot::timeline as timeline_plot;
use placekit::experiment::walk_frames;
use placekit::frames::LabelledFrames;
use placekit::Progress as _;
use placekit::{model_file, Model, TemporalModel};

use crate::args::ClassifyCmd;
use crate::output::FrameWriter;
use crate::progress::Bars;
use crate::usage::usage;

use placekit::evaluation::draw_scan_map;

pub(crate) fn classify(c: ClassifyCmd, bars: &Bars) -> Result<()> {
    if c.model.len() > 1 || c.fusion.is_some() {
        let bag = c.bag.as_deref().ok_or_else(|| {
            usage("several models (or --fusion) classify a bag: --bag FILE with one --topic per model")
        })?;
        return crate::bag::classify_fused_bag(&c, bag, bars);
    }
    let path = c
        .model
        .first()
        .ok_or_else(|| usage("classify needs --model"))?;
    let mut model = model_file::load_for_inference(path)?;
    let explicit_temporal = c.temporal.temporal()?.is_some();
    c.temporal.apply_to(&mut model)?;
    let sources = [
        !c.inputs.is_empty(),
        c.sequence.is_some(),
        c.list.is_some(),
        c.bag.is_some(),
        !c.laser.laser_log.is_empty(),
    ];
    if sources.iter().filter(|&&s| s).count() != 1 {
        return Err(usage("give exactly one of: image files/folders, --sequence FILE, --list FILE (or `-` for stdin), --bag FILE --topic T, --laser-log FILE"));
    }
    if !c.laser.laser_log.is_empty() {
        return classify_scans(&model, &c, bars);
    }
    if let Some(bag) = &c.bag {
        return crate::bag::classify(&model, &c, bag, bars);
    }
    let mut writer = crate::output::frame_writer(c.format, model.classes().clone())?;
    if c.list.as_deref() == Some(Path::new("-")) {
        return classify_stdin(&model, &mut writer, c.plot.as_deref(), c.strict);
    }
    let seq = if let Some(s) = &c.sequence {
        Sequence::read(s)?
    } else if let Some(l) = &c.list {
        let text =
            placekit::core::bounded_read::read_text(l, placekit::core::bounded_read::SEQUENCE)?;
        let base = l.parent().unwrap_or(Path::new("."));
        let paths: Vec<PathBuf> = text
            .lines()
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .map(|s| base.join(s))
            .collect();
        Sequence::of_images(&paths)?
    } else {
        Sequence::of_images(&c.inputs)?
    };
    if seq.is_empty() {
        return Err(usage("no images to classify"));
    }
    if !c.inputs.is_empty() && !explicit_temporal {
        model.set_temporal(TemporalModel::None)?;
        errln!(
            "placekit: {} image(s) classified one by one: files and folders are not a sequence (--integrate bayes runs the filter over them in this order; --sequence and --list are sequences)",
            seq.len()
        );
    }
    classify_frames(
        &model,
        LabelledFrames::Images(&seq),
        &c,
        &mut writer,
        None,
        bars,
    )
}

/// Classifies labelled frames (a sequence's images, a log's scans) one line each, through the
/// model's stream: the integrator restarts at each segment (and at label changes for an
/// oracle reset); a frame that cannot be described gets an error line and is skipped by the
/// integrator (with `--strict` it ends the command).
fn classify_frames<W: Write>(
    model: &Model,
    frames: LabelledFrames,
    c: &ClassifyCmd,
    writer: &mut FrameWriter<W>,
    mut tracker: Option<placekit::map::room_category::RoomTracker>,
    bars: &Bars,
) -> Result<()> {
    let evidence = frames.evidence(model, bars)?;
    bars.finish();
    let timeline = frames.timeline();
    let frame_truth = placekit::experiment::truth(model, &timeline, None);
    let (mut outputs, mut truth) = (Vec::new(), Vec::new());
    walk_frames(
        model,
        &timeline,
        |i| evidence.frame(i),
        |i, out| -> Result<()> {
            let name = frames.frame_name(i);
            match out {
                Ok(o) => {
                    let label = timeline.frames[i].label.as_deref();
                    let room = match (&mut tracker, &frames) {
                        (Some(t), LabelledFrames::Scans(set)) => match set.scans[i].pose {
                            Some(p) => Some(placekit::frame_lines::RoomColumns::of(
                                &t.update(p.x, p.y, &o.posterior())?,
                                model.classes(),
                            )),
                            None => None,
                        },
                        _ => None,
                    };
                    writer.write_in_room(i, &name, label, &o, room.as_ref())?;
                    truth.push(frame_truth[i]);
                    outputs.push(o);
                }
                Err(e) if c.strict => return Err(anyhow::anyhow!("frame {i}: {e}")),
                Err(e) => writer.write_error(i, &name.to_string_lossy(), &e.to_string())?,
            }
            Ok(())
        },
    )?;
    writer.flush()?;
    if let Some(p) = &c.plot {
        let labelled = timeline.frames.iter().any(|f| f.label.is_some());
        let t = placekit::timeline_tracks(labelled.then_some(truth.as_slice()), &outputs);
        let title = match frames {
            LabelledFrames::Images(_) => "placekit classify",
            LabelledFrames::Scans(_) => "placekit classify (laser)",
        };
        timeline_plot(p, model.classes().names(), &t, title)?;
    }
    if let (Some(p), LabelledFrames::Scans(set)) = (&c.map, frames) {
        draw_scan_map(p, model, set, &outputs, true)?;
    }
    Ok(())
}

/// Frame by frame from stdin, printing each answer as soon as it is known. Blank lines are
/// skipped (they use no frame number); a line whose image cannot be read or classified, or
/// that is not UTF-8, gets an error line and the stream goes on (with `strict`, it ends the
/// command).
fn classify_stdin<W: Write>(
    model: &Model,
    writer: &mut FrameWriter<W>,
    plot: Option<&Path>,
    strict: bool,
) -> Result<()> {
    let mut stream = model.stream()?;
    let mut outputs = Vec::new();
    let mut frame = 0;
    // A path per line: 64 KiB is 16 times PATH_MAX.
    let lines =
        placekit::core::bounded_read::BoundedLines::new(std::io::stdin().lock(), "stdin", 64 << 10);
    for line in lines {
        let line = line?;
        let text = std::str::from_utf8(&line).map(str::trim);
        if text.is_ok_and(str::is_empty) {
            continue;
        }
        let i = frame;
        frame += 1;
        let result = match text {
            Ok(p) => model
                .image_loader()
                .load_gray(Path::new(p))
                .and_then(|img| stream.push(&img))
                .map_err(|e| e.to_string()),
            Err(_) => Err(format!(
                "the path is not UTF-8 text (bytes {:02x?}); rename the file or list it in UTF-8",
                line.trim_ascii()
            )),
        };
        let shown = text.unwrap_or("");
        match result {
            Ok(o) => {
                writer.write(i, Path::new(shown), None, &o)?;
                if plot.is_some() {
                    outputs.push(o);
                }
            }
            Err(e) if strict => {
                writer.flush()?;
                return Err(anyhow::anyhow!("frame {i}: {e}"));
            }
            Err(e) => writer.write_error(i, shown, &e)?,
        }
        writer.flush()?;
    }
    if let Some(p) = plot {
        timeline_plot(
            p,
            model.classes().names(),
            &placekit::timeline_tracks(None, &outputs),
            "placekit classify",
        )?;
    }
    Ok(())
}

/// `classify --laser-log`: one line per scan, frame by frame through the stream.
fn classify_scans(model: &Model, c: &ClassifyCmd, bars: &Bars) -> Result<()> {
    let set = c.laser.read(bars)?;
    let tracker = match &c.rooms {
        Some(yaml) => {
            let (grid, rooms) = placekit::map::output::read_labels(yaml)?;
            let params = placekit::room_labels::RoomLabelParams::default();
            let allowed = placekit::room_labels::room_classes(model, &params)?;
            Some(placekit::map::room_category::RoomTracker::new(
                grid,
                rooms,
                model.classes().len(),
                params.rule,
                allowed,
                params.reach,
            )?)
        }
        None => None,
    };
    let mut writer = placekit::frame_lines::FrameWriter::with_rooms(
        crate::output::stdout(),
        c.format,
        model.classes().clone(),
        tracker.is_some(),
    )?;
    classify_frames(
        model,
        LabelledFrames::Scans(&set),
        c,
        &mut writer,
        tracker,
        bars,
    )
}
