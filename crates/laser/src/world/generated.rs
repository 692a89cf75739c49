//! Procedural apartments, so that the demo and tests need no downloaded data: a corridor
//! with rooms on both sides, in the R2V plan format (in metres, so a plan's scale is 1).
//!
//! Layout (seeded): a corridor 1.2 to 1.6 m wide; above it a living room (5 to 7 m wide, 4
//! to 5.5 m deep) and a bedroom (3 to 3.8 m square-ish); below it a bathroom (1.6 to 2.2 m by
//! 1.6 to 2.2 m) and a second bedroom; the corridor runs their whole length. Every room opens onto
//! the corridor through a 0.85 m door. These are drawings of a plausible home, not real ones:
//! real floor plans are in `../shared/data/laser/floorplans-r2v`.

use placekit_core::SplitMix64;

use super::floorplan::PlanRow;

/// The room categories a generated apartment contains.
pub const CATEGORIES: [&str; 4] = ["living_room", "corridor", "bathroom", "bedroom"];

fn row(a: (f64, f64), b: (f64, f64), category: &str) -> PlanRow {
    PlanRow {
        a,
        b,
        category: category.to_string(),
    }
}

/// The plan of apartment `seed` (coordinates in metres, y down as in plan files).
pub fn apartment(seed: u64) -> Vec<PlanRow> {
    let mut g = SplitMix64::new(seed);
    let corridor = g.uniform(1.2, 1.6);
    let (living_w, living_d) = (g.uniform(5.0, 7.0), g.uniform(4.0, 5.5));
    let (bed_w, bed_d) = (g.uniform(3.0, 3.8), g.uniform(3.0, 3.8));
    let (bath_w, bath_d) = (g.uniform(1.6, 2.2), g.uniform(1.6, 2.2));
    let (bed2_w, bed2_d) = (g.uniform(3.0, 3.8), g.uniform(3.0, 3.8));
    let top = living_d.max(bed_d);
    let length = (living_w + bed_w).max(bath_w + bed2_w);
    let (y0, y1) = (top, top + corridor);
    let bottom = y1 + bath_d.max(bed2_d);
    let mut rows = vec![
        // Outline.
        row((0.0, 0.0), (length, 0.0), "wall"),
        row((0.0, bottom), (length, bottom), "wall"),
        row((0.0, 0.0), (0.0, bottom), "wall"),
        row((length, 0.0), (length, bottom), "wall"),
        // Corridor walls.
        row((0.0, y0), (length, y0), "wall"),
        row((0.0, y1), (length, y1), "wall"),
        // Room partitions.
        row((living_w, 0.0), (living_w, y0), "wall"),
        row((bath_w, y1), (bath_w, bottom), "wall"),
    ];
    let door = 0.85;
    let mut door_at = |x0: f64, x1: f64, y: f64, g: &mut SplitMix64| {
        let x = g.uniform(x0 + 0.3, (x1 - 0.3 - door).max(x0 + 0.3));
        rows.push(row((x, y), (x + door, y), "door"));
    };
    door_at(0.0, living_w, y0, &mut g);
    door_at(living_w, length, y0, &mut g);
    door_at(0.0, bath_w, y1, &mut g);
    door_at(bath_w, length, y1, &mut g);
    let label = |x: f64, y: f64, c: &str| row((x - 0.1, y - 0.1), (x + 0.1, y + 0.1), c);
    rows.push(label(living_w / 2.0, top / 2.0, "living_room"));
    rows.push(label((living_w + length) / 2.0, top / 2.0, "bedroom"));
    rows.push(label(length / 2.0, (y0 + y1) / 2.0, "corridor"));
    rows.push(label(bath_w / 2.0, (y1 + bottom) / 2.0, "bathroom"));
    rows.push(label(
        (bath_w + length) / 2.0,
        (y1 + bottom) / 2.0,
        "bedroom",
    ));
    rows
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::floorplan::{build, FloorplanParams};

    #[test]
    fn apartments_have_their_five_rooms() {
        for seed in 0..20 {
            let p = FloorplanParams {
                scale: Some(1.0),
                ..FloorplanParams::default()
            };
            let w = build(&apartment(seed), "a", &p).unwrap();
            let mut cats: Vec<&str> = w.regions().iter().map(|r| r.category.as_str()).collect();
            cats.sort_unstable();
            assert_eq!(
                cats,
                ["bathroom", "bedroom", "bedroom", "corridor", "living_room"],
                "seed {seed}"
            );
            assert!(w.dropped.is_empty());
        }
        assert_eq!(apartment(3), apartment(3));
    }
}
