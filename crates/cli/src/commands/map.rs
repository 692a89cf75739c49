//! `map`: a map's rooms labelled from a run's scans, written as a picture, a room-id image and
//! GeoJSON, and scored by floor area against labelled scans.

use std::io::Write;

use anyhow::{Context, Result};
use placekit::map::room_category::Aggregation;
use placekit::map::{output, segment};
use placekit::model_file;
use placekit::room_labels::{label_rooms, LabelledMap, RoomLabelParams};

use super::segment_map::{map_of_scans, params};
use crate::args::MapCmd;

/// Runs `map`.
pub fn map(c: MapCmd, progress: &dyn placekit::Progress) -> Result<()> {
    let model = model_file::load(&c.model)?;
    let rule = Aggregation::parse(&c.room_decision)?;
    let seg = params(&c.segment, c.segment.method()?)?;
    let whole = c
        .laser
        .read_whole(&c.laser.laser_log, &c.laser.labels, progress)?;
    let first = &c.laser.laser_log[0];
    let grid = match &c.map {
        Some(m) => placekit::map::load(m, c.resolution)?,
        None => map_of_scans(&whole.scans, first, c.resolution, c.save_map.as_deref())?,
    };
    let scans = c.laser.selected(whole)?;
    let start = std::time::Instant::now();
    let rooms = segment(&grid, &seg).with_context(|| first.display().to_string())?;
    let doors = placekit::map::doorway::doorways(&grid, &rooms);
    let label_params = RoomLabelParams {
        rule,
        room_classes: (!c.room_classes.is_empty()).then(|| c.room_classes.clone()),
        equal_priors: c.equal_priors,
        ..Default::default()
    };
    let labelled = label_rooms(&model, &scans, grid, rooms, doors, &label_params)?;
    let seconds = start.elapsed().as_secs_f64();
    write_outputs(&c, &labelled)?;
    print(&c, &labelled, scans.scans.len(), seconds)
}

/// A room's category name and confidence.
fn category_of(
    l: &LabelledMap,
    cats: &[Option<placekit::map::room_category::RoomCategory>],
    id: u32,
) -> Option<(String, f64, usize)> {
    cats.get(id as usize - 1)?
        .as_ref()
        .map(|c| (l.classes[c.class].clone(), c.confidence, c.frames))
}

fn write_outputs(c: &MapCmd, l: &LabelledMap) -> Result<()> {
    let cats = l.categories();
    if let Some(png) = &c.room_ids {
        let mut extra =
            String::from("# each room's category (confidence, scans), by id\ncategories:\n");
        for id in 1..=l.rooms.rooms() as u32 {
            match category_of(l, &cats, id) {
                Some((name, conf, n)) => {
                    extra += &format!(
                        "  - {{id: {id}, category: {name}, confidence: {conf:.4}, scans: {n}}}\n"
                    )
                }
                None => extra += &format!("  - {{id: {id}, category: null}}\n"),
            }
        }
        output::write_labels_noting(&l.grid, &l.rooms, png, &extra)?;
    }
    if let Some(png) = &c.picture {
        let marked: Vec<usize> = l
            .doorways
            .iter()
            .flat_map(|d| d.cells.iter().copied())
            .collect();
        let colour = |id: u32| {
            cats.get(id as usize - 1)?.as_ref().map(|cat| {
                // Paler the less sure.
                let base = output::category_colour(cat.class);
                let keep = 0.35 + 0.65 * cat.confidence;
                base.map(|v| (255.0 - keep * (255.0 - v as f64)).round() as u8)
            })
        };
        output::write_coloured(&l.grid, &l.rooms, colour, &marked, &l.path, png)?;
    }
    if let Some(path) = &c.geojson {
        output::write_geojson(
            &l.grid,
            &l.rooms,
            |id| {
                let mut m = serde_json::Map::new();
                match category_of(l, &cats, id) {
                    Some((name, conf, n)) => {
                        m.insert("category".into(), name.into());
                        m.insert("confidence".into(), conf.into());
                        m.insert("scans".into(), n.into());
                    }
                    None => {
                        m.insert("category".into(), serde_json::Value::Null);
                        m.insert("scans".into(), 0.into());
                    }
                }
                m
            },
            path,
        )?;
    }
    Ok(())
}

fn print(c: &MapCmd, l: &LabelledMap, scans: usize, seconds: f64) -> Result<()> {
    let cats = l.categories();
    let truth = l.true_categories();
    let summary = output::summarise(&l.grid, &l.rooms);
    let score = l.score();
    let mut out = std::io::stdout().lock();
    if c.json {
        let rooms: Vec<_> = summary
            .iter()
            .map(|r| {
                let mut j = serde_json::json!({"id": r.id, "area_m2": r.area, "centre": [r.centre.0, r.centre.1]});
                if let Some((name, conf, n)) = category_of(l, &cats, r.id) {
                    j["category"] = name.into();
                    j["confidence"] = conf.into();
                    j["scans"] = n.into();
                }
                if let Some(t) = truth.as_ref().and_then(|t| t[r.id as usize - 1].as_ref()) {
                    j["true_category"] = l.classes[t.class].clone().into();
                }
                j
            })
            .collect();
        let doors: Vec<_> = l
            .doorways
            .iter()
            .map(|d| serde_json::json!({"rooms": [d.rooms.0, d.rooms.1], "position": [d.position.0, d.position.1], "width_m": d.width}))
            .collect();
        let mut doc = serde_json::json!({
            "model": c.model.display().to_string(),
            "room_decision": l.rule.name(),
            "scans": scans,
            "unplaced_scans": l.unplaced,
            "seconds": seconds,
            "rooms": rooms,
            "doorways": doors,
        });
        if let Some(s) = &score {
            doc["score"] = serde_json::json!({
                "rooms": s.rooms, "right": s.right, "area_m2": s.area,
                "area_right_m2": s.area_right, "area_share": s.area_share(),
            });
        }
        writeln!(out, "{}", serde_json::to_string_pretty(&doc)?)?;
        return Ok(());
    }
    writeln!(
        out,
        "{} rooms, {} doorways; {} scans ({} in no room) labelled them in {:.2} s ({} decision)",
        l.rooms.rooms(),
        l.doorways.len(),
        scans,
        l.unplaced,
        seconds,
        l.rule.name()
    )?;
    for r in &summary {
        let cat = match category_of(l, &cats, r.id) {
            Some((name, conf, n)) => format!("{name:<14} {:5.1} %  {n:5} scans", 100.0 * conf),
            None => "(no scan)".to_string(),
        };
        let t = truth
            .as_ref()
            .and_then(|t| t[r.id as usize - 1].as_ref())
            .map(|t| format!("  truth {}", l.classes[t.class]))
            .unwrap_or_default();
        writeln!(
            out,
            "room {:3}  {:8.2} m²  ({:.2}, {:.2}) m  {cat}{t}",
            r.id, r.area, r.centre.0, r.centre.1
        )?;
    }
    if let Some(s) = score {
        writeln!(
            out,
            "labelled right: {} of {} rooms, {:.1} of {:.1} m² ({:.1} % of the floor area)",
            s.right,
            s.rooms,
            s.area_right,
            s.area,
            100.0 * s.area_share()
        )?;
    }
    Ok(())
}
