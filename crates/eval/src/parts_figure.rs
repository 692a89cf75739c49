//! Pictures of the spatial hierarchy (Uršič et al. 2013): the library's parts layer by layer
//! (their Fig. 2) and the parts found in one scan, coloured by type (their Fig. 4).
//!
//! A layer-1 part is drawn as a short segment in its orientation; a composition as its two
//! subparts, recursively, each placed where the composition puts it (central part and
//! neighbour about their geometric mean), in the part's most frequent training orientation.
//! PNG or SVG, written atomically, text in the bundled font.

use std::path::Path;

use placekit_core::{Error, Result};
use placekit_laser::shop::{Part, PartLibrary};
use placekit_laser::Scan;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::plot::{colour, render, Figure, FONT};

/// Length of a drawn layer-1 edge (metres).
const EDGE: f64 = 0.12;
/// Side of one part's cell in the library figure (pixels).
const CELL: i32 = 72;
/// Parts per row of the library figure.
const PER_ROW: usize = 20;

/// The layer-1 edges a part of `layer` and type `kind` is made of, at `(x, y)` with
/// orientation `theta`: (x, y, theta) each.
fn edges(
    lib: &PartLibrary,
    layer: usize,
    kind: usize,
    x: f64,
    y: f64,
    theta: f64,
    out: &mut Vec<(f64, f64, f64)>,
) {
    if layer <= 1 {
        out.push((x, y, theta));
        return;
    }
    let Some(c) = lib.layers.get(layer - 2).and_then(|l| l.parts.get(kind)) else {
        return;
    };
    let (cs, sn) = (theta.cos(), theta.sin());
    let (vx, vy) = (
        cs * c.dx as f64 - sn * c.dy as f64,
        sn * c.dx as f64 + cs * c.dy as f64,
    );
    edges(
        lib,
        layer - 1,
        c.central as usize,
        x - vx / 2.0,
        y - vy / 2.0,
        theta,
        out,
    );
    edges(
        lib,
        layer - 1,
        c.neighbour as usize,
        x + vx / 2.0,
        y + vy / 2.0,
        theta + c.dtheta as f64,
        out,
    );
}

/// The end points of a drawn edge at `(x, y)` with orientation `t`.
fn ends((x, y, t): (f64, f64, f64)) -> ((f64, f64), (f64, f64)) {
    let (dx, dy) = (EDGE / 2.0 * t.cos(), EDGE / 2.0 * t.sin());
    ((x - dx, y - dy), (x + dx, y + dy))
}

struct LibraryFigure<'a> {
    lib: &'a PartLibrary,
    rows: Vec<(usize, usize, usize)>,
}

impl Figure for LibraryFigure<'_> {
    fn draw_on<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
        root.fill(&WHITE).map_err(e)?;
        let mut y0 = 10;
        for &(layer, first, count) in &self.rows {
            if first == 0 {
                root.draw(&Text::new(
                    format!("layer {layer}: {} parts", self.lib.layer_size(layer)),
                    (10, y0),
                    (FONT, 16).into_font(),
                ))
                .map_err(e)?;
                y0 += 22;
            }
            // The scale of this layer: its largest part fits the cell.
            let radius = match layer {
                1 => EDGE,
                l => self.lib.layers[l - 2].params.radius as f64 * 0.5 + EDGE,
            };
            let scale = (CELL as f64 * 0.42) / radius.max(1e-3);
            for i in 0..count {
                let kind = first + i;
                let (cx, cy) = (10 + i as i32 * CELL + CELL / 2, y0 + CELL / 2);
                root.draw(&Rectangle::new(
                    [
                        (10 + i as i32 * CELL + 1, y0 + 1),
                        (10 + (i as i32 + 1) * CELL - 1, y0 + CELL - 1),
                    ],
                    RGBColor(230, 230, 230),
                ))
                .map_err(e)?;
                let theta = match layer {
                    1 => (kind as f64 * 10.0).to_radians(),
                    l => self.lib.layers[l - 2].parts[kind].orientation as f64,
                };
                let mut segs = Vec::new();
                edges(self.lib, layer, kind, 0.0, 0.0, theta, &mut segs);
                let col = colour(Some(kind));
                for seg in segs {
                    let (a, b) = ends(seg);
                    let p = |(u, v): (f64, f64)| {
                        (
                            cx + (u * scale).round() as i32,
                            cy - (v * scale).round() as i32,
                        )
                    };
                    root.draw(&PathElement::new(vec![p(a), p(b)], col.stroke_width(2)))
                        .map_err(e)?;
                }
            }
            y0 += CELL + 6;
        }
        root.present().map_err(e)?;
        Ok(())
    }
}

/// Draws every part of every layer of `lib` to `path` (`.png` or `.svg`).
pub fn library_figure(path: &Path, lib: &PartLibrary) -> Result<()> {
    let mut rows = Vec::new();
    for layer in 1..=lib.top() {
        let n = lib.layer_size(layer);
        for first in (0..n).step_by(PER_ROW) {
            rows.push((layer, first, PER_ROW.min(n - first)));
        }
    }
    let titles = lib.top() as i32;
    let h = 20 + titles * 22 + rows.len() as i32 * (CELL + 6);
    let w = 20 + PER_ROW as i32 * CELL;
    render(path, (w as u32, h as u32), &LibraryFigure { lib, rows })
}

struct ScanPartsFigure<'a> {
    lib: &'a PartLibrary,
    scan: &'a Scan,
    parts: &'a [Part],
    title: &'a str,
    extent: f64,
}

impl Figure for ScanPartsFigure<'_> {
    fn draw_on<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
        root.fill(&WHITE).map_err(e)?;
        let r = self.extent;
        let mut chart = ChartBuilder::on(&root)
            .caption(self.title, (FONT, 16))
            .margin(10)
            .build_cartesian_2d(-r..r, -r..r)
            .map_err(e)?;
        let grey = RGBColor(150, 150, 150);
        chart
            .draw_series(
                self.scan
                    .points()
                    .into_iter()
                    .map(|(x, y)| Circle::new((x as f64, y as f64), 1, grey.filled())),
            )
            .map_err(e)?;
        chart
            .draw_series(std::iter::once(Circle::new((0.0, 0.0), 5, BLACK.filled())))
            .map_err(e)?;
        for p in self.parts {
            let mut segs = Vec::new();
            let kind = p.kind as usize
                + if p.layer == 1 {
                    ((p.theta.to_degrees() / 10.0).round() as usize) % 18
                } else {
                    0
                };
            edges(
                self.lib,
                p.layer as usize,
                p.kind as usize,
                p.x as f64,
                p.y as f64,
                p.theta as f64,
                &mut segs,
            );
            let col = colour(Some(kind));
            for seg in segs {
                let (a, b) = ends(seg);
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![a, b],
                        col.stroke_width(2),
                    )))
                    .map_err(e)?;
            }
        }
        root.present().map_err(e)?;
        Ok(())
    }
}

/// Draws a scan's points (grey), the robot (black) and `parts` coloured by type (layer-1
/// edges by orientation) to `path`; `extent` metres each side of the robot.
pub fn scan_parts_figure(
    path: &Path,
    lib: &PartLibrary,
    scan: &Scan,
    parts: &[Part],
    extent: f64,
    title: &str,
) -> Result<()> {
    if !(extent.is_finite() && extent > 0.0) {
        return Err(Error::Plot {
            path: path.to_path_buf(),
            message: "the extent must be positive".into(),
        });
    }
    render(
        path,
        (900, 930),
        &ScanPartsFigure {
            lib,
            scan,
            parts,
            title,
            extent,
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use placekit_laser::ScanGeometry;

    #[test]
    fn figures_are_drawn() {
        let beams = 360;
        let step = std::f32::consts::TAU / beams as f32;
        let ranges: Vec<f32> = (0..beams)
            .map(|i| {
                2.0 / (i as f32 * step)
                    .cos()
                    .abs()
                    .max((i as f32 * step).sin().abs())
            })
            .collect();
        let g = ScanGeometry {
            beams,
            start_angle: 0.0,
            angle_step: step,
            max_range: 10.0,
        };
        let scan = Scan::new(ranges, g, 0.0, None).unwrap();
        let lib = PartLibrary::learn(
            &[&scan, &scan],
            &placekit_laser::shop::LibraryParams::up_to(2, 12),
        )
        .unwrap();
        let d = tempfile::tempdir().unwrap();
        library_figure(&d.path().join("lib.png"), &lib).unwrap();
        let parts = lib.infer(&scan, 2).unwrap();
        scan_parts_figure(
            &d.path().join("parts.png"),
            &lib,
            &scan,
            &parts,
            3.0,
            "parts",
        )
        .unwrap();
        let img = image::open(d.path().join("parts.png")).unwrap().to_rgb8();
        assert!(!parts.is_empty());
        // Parts overlap (a composition shares edges with its neighbours): the last one drawn
        // shows its colour.
        let c = colour(Some(parts[parts.len() - 1].kind as usize));
        assert!(
            img.pixels().any(|p| p.0 == [c.0, c.1, c.2]),
            "the last part's colour is drawn"
        );
        assert!(scan_parts_figure(&d.path().join("x.gif"), &lib, &scan, &parts, 3.0, "x").is_err());
    }
}
