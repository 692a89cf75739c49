//! `segment-map`: a map cut into rooms, its outputs and scores; the ipa benchmark.

use std::io::Write;

use anyhow::{Context, Result};
use placekit::map::benchmark::{self, Variant};
use placekit::map::segment::{segment, Method, SegmentParams};
use placekit::map::{ipa, output, score};

use crate::args::{SegmentFlags, SegmentMapCmd};

/// The segmentation `c` asks for, by `method`.
pub(crate) fn params(c: &SegmentFlags, method: Method) -> Result<SegmentParams> {
    let mut p = SegmentParams::of(method);
    p.merge_islands = match c.merge_islands.as_deref().unwrap_or("default") {
        "default" => p.merge_islands,
        "off" => None,
        v => match v.parse::<f64>() {
            Ok(s) if (0.0..1.0).contains(&s) => Some(s),
            _ => {
                return Err(placekit::core::Error::param(
                    "merge-islands",
                    format!("`{v}`: a share of a room's border in [0, 1), or off"),
                )
                .into())
            }
        },
    };
    if let Some(a) = c.min_area {
        p.min_area = a;
    }
    if let Some(a) = c.max_area {
        p.max_area = a;
    }
    p.fill_enclosed = !c.no_fill;
    p.fill_unreached = !c.no_fill;
    p.check()?;
    Ok(p)
}

/// Runs `segment-map`.
pub fn segment_map(c: SegmentMapCmd) -> Result<()> {
    if let Some(dir) = &c.benchmark {
        return run_benchmark(&c, dir);
    }
    let p = params(&c.segment, c.segment.method()?)?;
    let (path, grid) = match (&c.map, &c.laser_log) {
        (Some(path), _) => (path, placekit::map::load(path, c.resolution)?),
        (None, Some(log)) => (log, map_of_log(log, c.resolution, c.save_map.as_deref())?),
        (None, None) => unreachable!("clap requires a map, a log or --benchmark"),
    };
    let start = std::time::Instant::now();
    let rooms = segment(&grid, &p).with_context(|| path.display().to_string())?;
    let seconds = start.elapsed().as_secs_f64();
    let scores = match &c.ground_truth {
        Some(gt) => {
            let (truth, width, _) = ipa::load_ground_truth(gt)?;
            if width != grid.width() || truth.len() != grid.cells().len() {
                anyhow::bail!(
                    "{}: {} x {} cells, the map {} x {}",
                    gt.display(),
                    width,
                    truth.len() / width,
                    grid.width(),
                    grid.height()
                );
            }
            Some(score::score(rooms.labels(), &truth)?)
        }
        None => None,
    };
    if let Some(l) = &c.labels {
        output::write_labels(&grid, &rooms, l)?;
    }
    let doors = placekit::map::doorway::doorways(&grid, &rooms);
    if let Some(pic) = &c.picture {
        let marked: Vec<usize> = doors.iter().flat_map(|d| d.cells.iter().copied()).collect();
        output::write_picture(&grid, &rooms, &marked, pic)?;
    }
    let summary = output::summarise(&grid, &rooms);
    let mut out = crate::output::stdout();
    if c.json {
        let rooms_json: Vec<_> = summary
            .iter()
            .map(|r| serde_json::json!({"id": r.id, "area_m2": r.area, "centre": [r.centre.0, r.centre.1]}))
            .collect();
        let doors_json: Vec<_> = doors
            .iter()
            .map(|d| serde_json::json!({"rooms": [d.rooms.0, d.rooms.1], "position": [d.position.0, d.position.1], "width_m": d.width}))
            .collect();
        let mut doc = serde_json::json!({
            "map": path.display().to_string(),
            "method": p.method.name(),
            "seconds": seconds,
            "rooms": rooms_json,
            "doorways": doors_json,
        });
        if let Some(s) = scores {
            doc["recall"] = s.recall.into();
            doc["precision"] = s.precision.into();
            doc["ground_truth_rooms"] = s.rooms.into();
        }
        writeln!(out, "{}", serde_json::to_string_pretty(&doc)?)?;
        out.flush()?;
        return Ok(());
    }
    writeln!(
        out,
        "{}: {} rooms, {} doorways by {} segmentation in {:.3} s",
        path.display(),
        summary.len(),
        doors.len(),
        p.method.name(),
        seconds
    )?;
    for r in &summary {
        writeln!(
            out,
            "room {:3}  {:8.2} m²  centre ({:.2}, {:.2}) m",
            r.id, r.area, r.centre.0, r.centre.1
        )?;
    }
    for d in &doors {
        writeln!(
            out,
            "doorway  rooms {}-{}  at ({:.2}, {:.2}) m  {:.2} m",
            d.rooms.0, d.rooms.1, d.position.0, d.position.1, d.width
        )?;
    }
    if let Some(s) = scores {
        writeln!(
            out,
            "against {} ground-truth rooms: recall {:.1} %, precision {:.1} % ({} segments scored)",
            s.rooms,
            100.0 * s.recall,
            100.0 * s.precision,
            s.segments
        )?;
    }
    out.flush()?;
    Ok(())
}

/// The map a log's scans draw, saved as a ROS map at `save` when given.
fn map_of_log(
    log: &std::path::Path,
    resolution: Option<f64>,
    save: Option<&std::path::Path>,
) -> Result<placekit::map::OccupancyGrid> {
    let input = placekit::scan_input::ScanInput::default();
    let set = input.read_whole(&[log.to_path_buf()], &[], &placekit::NoProgress)?;
    Ok(placekit::room_labels::map_of_scans(
        &set.scans, log, resolution, save,
    )?)
}

fn run_benchmark(c: &SegmentMapCmd, dir: &std::path::Path) -> Result<()> {
    let methods: Vec<Method> = match c.segment.method.as_deref().unwrap_or("all") {
        "all" => Method::ALL.to_vec(),
        m => vec![Method::parse(m)?],
    };
    let variants: Vec<Variant> = match c.variant.as_str() {
        "all" => Variant::ALL.to_vec(),
        v => vec![Variant::parse(v)?],
    };
    let mut out = crate::output::stdout();
    writeln!(
        out,
        "| maps | method | maps scored | recall | precision | s per map |"
    )?;
    writeln!(out, "| --- | --- | ---: | ---: | ---: | ---: |")?;
    for &v in &variants {
        for &m in &methods {
            let p = params(&c.segment, m)?;
            let (results, missing) = benchmark::run(dir, v, &p)?;
            let n = results.len() as f64;
            let mean = |f: fn(&benchmark::MapResult) -> f64| results.iter().map(f).sum::<f64>() / n;
            writeln!(
                out,
                "| {} | {} | {}{} | {:.1} % | {:.1} % | {:.3} |",
                v.name(),
                m.name(),
                results.len(),
                if missing.is_empty() {
                    String::new()
                } else {
                    format!(" (no {})", missing.join(", "))
                },
                100.0 * mean(|r| r.score.recall),
                100.0 * mean(|r| r.score.precision),
                mean(|r| r.seconds)
            )?;
            out.flush()?;
        }
    }
    Ok(())
}
