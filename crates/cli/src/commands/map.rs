//! `map`: a map's rooms labelled from a run's scans (or scans simulated in its rooms), written
//! as a picture, a room-id image and GeoJSON, and scored by floor area against labelled scans.

use std::io::Write;

use anyhow::Result;
use placekit::map::room_category::Aggregation;
use placekit::model_file;
use placekit::room_labels::{
    label_map, CameraFrames, LabelledMap, MapRequest, RoomLabelParams, SimulatedScans,
};

use super::segment_map::params;
use crate::args::MapCmd;

/// Runs `map`.
pub fn map(c: MapCmd, progress: &dyn placekit::Progress) -> Result<()> {
    let model = model_file::load_for_inference(&c.model)?;
    let request = MapRequest {
        input: c.laser.clone(),
        map: c.map.clone(),
        resolution: c.resolution,
        save_map: c.save_map.clone(),
        segment: params(&c.segment, c.segment.method()?)?,
        labels: RoomLabelParams {
            rule: Aggregation::parse(&c.room_decision)?,
            room_classes: (!c.room_classes.is_empty()).then(|| c.room_classes.clone()),
            equal_priors: c.equal_priors,
            ..Default::default()
        },
        simulate: c.simulate.then(|| SimulatedScans {
            per_m2: c.simulate_density,
            seed: c.seed,
            ..Default::default()
        }),
        camera: match (&c.camera_model, &c.sequence) {
            (Some(m), Some(seq)) => Some(CameraFrames {
                model: model_file::load_for_inference(m)?,
                sequence: seq.clone(),
                class_map: placekit::core::name_pairs("class-map", &c.class_map)?,
                weight: c.camera_weight,
            }),
            _ => None,
        },
    };
    let start = std::time::Instant::now();
    let labelled = label_map(&model, &request, progress)?;
    let seconds = start.elapsed().as_secs_f64();
    if let Some(png) = &c.room_ids {
        labelled.write_room_ids(png)?;
    }
    if let Some(png) = &c.picture {
        labelled.write_picture(png)?;
    }
    if let Some(path) = &c.geojson {
        labelled.write_geojson(path)?;
    }
    print(&c, &labelled, seconds)
}

fn print(c: &MapCmd, l: &LabelledMap, seconds: f64) -> Result<()> {
    let mut out = crate::output::stdout();
    let doc = l.to_json();
    if c.json {
        let mut doc = doc;
        doc["model"] = c.model.display().to_string().into();
        doc["simulated"] = c.simulate.into();
        doc["seconds"] = seconds.into();
        writeln!(out, "{}", serde_json::to_string_pretty(&doc)?)?;
        out.flush()?;
        return Ok(());
    }
    let unplaced = if l.path.is_empty() {
        String::new()
    } else {
        format!("; {} scans of the run in no room", l.unplaced)
    };
    writeln!(
        out,
        "{} rooms, {} doorways; {} {}scans labelled them in {:.2} s ({} decision{unplaced})",
        l.rooms.rooms(),
        l.doorways.len(),
        doc["scans"],
        if c.simulate { "simulated " } else { "" },
        seconds,
        l.rule.name(),
    )?;
    for r in doc["rooms"].as_array().into_iter().flatten() {
        let f = |k: &str| r[k].as_f64().unwrap_or(0.0);
        let cat = match r["category"].as_str() {
            Some(name) => format!(
                "{name:<14} {:5.1} %  {:5} scans",
                100.0 * f("confidence"),
                r["scans"]
            ),
            None => "(no scan)".to_string(),
        };
        let truth = r["true_category"]
            .as_str()
            .map(|t| format!("  truth {t}"))
            .unwrap_or_default();
        writeln!(
            out,
            "room {:3}  {:8.2} m²  ({:.2}, {:.2}) m  {cat}{truth}",
            r["id"],
            f("area_m2"),
            r["centre"][0].as_f64().unwrap_or(0.0),
            r["centre"][1].as_f64().unwrap_or(0.0),
        )?;
    }
    if let Some(s) = l.score() {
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
    out.flush()?;
    Ok(())
}
