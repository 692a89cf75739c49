//! The timeline figure of the VPC paper (Wu et al. 2009, Fig. 4): one horizontal bar per
//! track (ground truth, filtered prediction, unfiltered prediction, ...) over frame time, one
//! colour per class, grey for frames of no evaluated class ("other" in the paper); accuracy
//! against the window length (TBoW Figs. 2 and 4); the map of predicted categories at each
//! scan pose (Uršič et al. 2013, Figs. 9 and 10).
//!
//! Drawn with `plotters`: PNG through its bitmap backend (encoded by the `image` crate), SVG
//! through its SVG backend; text uses the bundled DejaVu Sans (no system fonts needed). Files
//! are written atomically.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use placekit_core::fsio::write_atomic;
use placekit_core::{Error, Result};
use placekit_laser::scan_set::ScanSet;
use plotters::coord::Shift;
use plotters::prelude::*;

/// One bar of the timeline: a class index per frame, `None` for "other".
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    /// Shown at the left of the bar.
    pub name: String,
    /// Class per frame.
    pub labels: Vec<Option<usize>>,
}

/// Class colours (Tableau 10), then repeated with lower saturation.
const PALETTE: [(u8, u8, u8); 10] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (188, 189, 34),
    (23, 190, 207),
    (127, 127, 127),
];
const OTHER: RGBColor = RGBColor(210, 210, 210);
pub(crate) const FONT: &str = "sans-serif";
const WIDTH: u32 = 1400;
const TRACK_HEIGHT: u32 = 56;

pub(crate) fn colour(class: Option<usize>) -> RGBColor {
    match class {
        Some(c) => {
            let (r, g, b) = PALETTE[c % PALETTE.len()];
            if c >= PALETTE.len() {
                RGBColor(r / 2 + 100, g / 2 + 100, b / 2 + 100)
            } else {
                RGBColor(r, g, b)
            }
        }
        None => OTHER,
    }
}

fn register_font() -> bool {
    static OK: OnceLock<bool> = OnceLock::new();
    *OK.get_or_init(|| {
        let bytes: &'static [u8] = include_bytes!("../../../assets/DejaVuSans.ttf");
        plotters::style::register_font(FONT, FontStyle::Normal, bytes).is_ok()
    })
}

/// Run-length encoding of a track: (start, end exclusive, class).
fn runs(labels: &[Option<usize>]) -> Vec<(usize, usize, Option<usize>)> {
    let mut out: Vec<(usize, usize, Option<usize>)> = Vec::new();
    for (i, &l) in labels.iter().enumerate() {
        match out.last_mut() {
            Some(r) if r.2 == l => r.1 = i + 1,
            _ => out.push((i, i + 1, l)),
        }
    }
    out
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    classes: &[String],
    tracks: &[Track],
    title: &str,
) -> std::result::Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let frames = tracks
        .iter()
        .map(|t| t.labels.len())
        .max()
        .unwrap_or(0)
        .max(1);
    let (chart_area, legend_area) = root.split_vertically(root.dim_in_pixel().1 - 50);
    let mut chart = ChartBuilder::on(&chart_area)
        .caption(title, (FONT, 20))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(150)
        .build_cartesian_2d(0f64..frames as f64, 0f64..tracks.len() as f64)
        .map_err(e)?;
    let names: Vec<String> = tracks.iter().map(|t| t.name.clone()).collect();
    let n = tracks.len();
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("frame")
        .x_label_formatter(&|x| format!("{}", x.round() as i64))
        .y_labels(n * 2 + 1)
        .y_label_formatter(&|y| {
            // Label the middle of each bar (bar 0 at the top).
            let f = y.fract();
            if (f - 0.5).abs() < 1e-6 && *y >= 0.0 {
                let k = *y as usize;
                if k < n {
                    return names[n - 1 - k].clone();
                }
            }
            String::new()
        })
        .label_style((FONT, 14))
        .draw()
        .map_err(e)?;
    for (k, t) in tracks.iter().enumerate() {
        let y0 = (n - 1 - k) as f64 + 0.15;
        let y1 = y0 + 0.7;
        chart
            .draw_series(runs(&t.labels).into_iter().map(|(a, b, c)| {
                Rectangle::new([(a as f64, y0), (b as f64, y1)], colour(c).filled())
            }))
            .map_err(e)?;
    }
    // Legend: a swatch and a name per class, then "other".
    let mut x = 160i32;
    let entries: Vec<(String, RGBColor)> = classes
        .iter()
        .enumerate()
        .map(|(i, c)| (c.clone(), colour(Some(i))))
        .chain(std::iter::once(("other".to_string(), OTHER)))
        .collect();
    for (name, col) in entries {
        legend_area
            .draw(&Rectangle::new([(x, 15), (x + 16, 31)], col.filled()))
            .map_err(e)?;
        legend_area
            .draw(&Text::new(
                name.clone(),
                (x + 22, 15),
                (FONT, 15).into_font(),
            ))
            .map_err(e)?;
        x += 40 + 9 * name.len() as i32;
    }
    root.present().map_err(e)?;
    Ok(())
}

/// Something drawable on any plotters backend.
pub(crate) trait Figure {
    fn draw_on<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String>;
}

/// The plot formats, by file extension.
const PLOT_EXTENSIONS: [&str; 2] = ["png", "svg"];

/// `path`'s extension in lower case ("" without one).
fn extension(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}

/// Checks, before the work, that a plot can be drawn to `path`: a known extension (`.png`,
/// `.svg`) and a writable place that is none of `inputs` ([`fsio::check_output`]).
///
/// [`fsio::check_output`]: placekit_core::fsio::check_output
pub fn check_path(path: &Path, inputs: &[&Path]) -> Result<()> {
    let ext = extension(path);
    if !PLOT_EXTENSIONS.contains(&ext.as_str()) {
        return Err(Error::Output {
            path: path.to_path_buf(),
            message: format!("unknown plot format `.{ext}` (use .png or .svg)"),
        });
    }
    placekit_core::fsio::check_output(path, inputs)
}

/// Draws `figure` to `path` (`.png` through the bitmap backend and the `image` encoder, or
/// `.svg`), written atomically.
pub(crate) fn render(path: &Path, (w, h): (u32, u32), figure: &impl Figure) -> Result<()> {
    let err = |message: String| Error::Plot {
        path: path.to_path_buf(),
        message,
    };
    if !register_font() {
        return Err(err("the bundled font could not be loaded".into()));
    }
    let ext = extension(path);
    match ext.as_str() {
        "png" => {
            let mut buf = vec![0u8; (w * h * 3) as usize];
            figure
                .draw_on(BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area())
                .map_err(err)?;
            write_png(path, &buf, w, h)
        }
        "svg" => write_atomic(path, svg_string((w, h), figure).map_err(err)?.as_bytes()),
        _ => Err(err(format!(
            "unknown plot format `.{ext}` (use .png or .svg)"
        ))),
    }
}

/// Draws `figure` as an SVG document in memory.
fn svg_string((w, h): (u32, u32), figure: &impl Figure) -> std::result::Result<String, String> {
    if !register_font() {
        return Err("the bundled font could not be loaded".into());
    }
    let mut s = String::new();
    figure.draw_on(SVGBackend::with_string(&mut s, (w, h)).into_drawing_area())?;
    Ok(s)
}

/// The plotting error of an in-memory figure (no file yet: the path says which figure).
fn in_memory(figure: &str) -> impl Fn(String) -> Error + '_ {
    move |message| Error::Plot {
        path: PathBuf::from(figure),
        message,
    }
}

struct TimelineFigure<'a> {
    classes: &'a [String],
    tracks: &'a [Track],
    title: &'a str,
}

impl Figure for TimelineFigure<'_> {
    fn draw_on<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        draw(root, self.classes, self.tracks, self.title)
    }
}

/// Draws the timeline to `path` (`.png` or `.svg`).
pub fn timeline(path: &Path, classes: &[String], tracks: &[Track], title: &str) -> Result<()> {
    render(
        path,
        timeline_size(tracks),
        &TimelineFigure {
            classes,
            tracks,
            title,
        },
    )
}

/// The timeline as an SVG document (for pages that inline their figures).
pub fn timeline_svg(classes: &[String], tracks: &[Track], title: &str) -> Result<String> {
    svg_string(
        timeline_size(tracks),
        &TimelineFigure {
            classes,
            tracks,
            title,
        },
    )
    .map_err(in_memory("timeline"))
}

fn timeline_size(tracks: &[Track]) -> (u32, u32) {
    (WIDTH, 80 + 50 + TRACK_HEIGHT * tracks.len().max(1) as u32)
}

struct LinesFigure<'a> {
    title: &'a str,
    x_label: &'a str,
    x_ticks: &'a [String],
    series: &'a [(String, Vec<f64>)],
}

impl Figure for LinesFigure<'_> {
    fn draw_on<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        draw_lines(root, self.title, self.x_label, self.x_ticks, self.series)
    }
}

/// A line chart of accuracy against a categorical x axis (e.g. the window length L = 1, 5,
/// ..., ∞), one line per series: the layout of the Temporal Bag-of-Words paper's Fig. 2 and 4.
/// Values are fractions (0..1) and drawn as percentages.
pub fn lines(
    path: &Path,
    title: &str,
    x_label: &str,
    x_ticks: &[String],
    series: &[(String, Vec<f64>)],
) -> Result<()> {
    render(
        path,
        LINES_SIZE,
        &LinesFigure {
            title,
            x_label,
            x_ticks,
            series,
        },
    )
}

/// The line chart of [`lines`] as an SVG document.
pub fn lines_svg(
    title: &str,
    x_label: &str,
    x_ticks: &[String],
    series: &[(String, Vec<f64>)],
) -> Result<String> {
    svg_string(
        LINES_SIZE,
        &LinesFigure {
            title,
            x_label,
            x_ticks,
            series,
        },
    )
    .map_err(in_memory("line chart"))
}

const LINES_SIZE: (u32, u32) = (900, 560);

fn draw_lines<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    x_ticks: &[String],
    series: &[(String, Vec<f64>)],
) -> std::result::Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let n = x_ticks.len().max(1);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FONT, 18))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(-0.3f64..(n as f64 - 0.7), 0f64..100f64)
        .map_err(e)?;
    let ticks = x_ticks.to_vec();
    chart
        .configure_mesh()
        .x_labels(n)
        .x_label_formatter(&|x| {
            let k = x.round();
            if (x - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < ticks.len() {
                ticks[k as usize].clone()
            } else {
                String::new()
            }
        })
        .x_desc(x_label)
        .y_desc("accuracy (%)")
        .label_style((FONT, 14))
        .draw()
        .map_err(e)?;
    for (i, (name, ys)) in series.iter().enumerate() {
        let c = colour(Some(i));
        chart
            .draw_series(LineSeries::new(
                ys.iter().enumerate().map(|(k, &y)| (k as f64, 100.0 * y)),
                c.stroke_width(2),
            ))
            .map_err(e)?
            .label(name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
        chart
            .draw_series(
                ys.iter()
                    .enumerate()
                    .map(|(k, &y)| Circle::new((k as f64, 100.0 * y), 3, c.filled())),
            )
            .map_err(e)?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font((FONT, 14))
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}

/// A map with poses coloured by class: the room-categorization papers' figures of predicted
/// categories over a building (Mozos et al. 2005, Fig. 5; Uršič et al. 2013, Figs. 9 and 10).
#[derive(Clone, Debug, Default)]
pub struct PoseMap {
    /// The map: obstacle points in metres (drawn light grey), e.g. scan end points or wall
    /// cells.
    pub background: Vec<(f64, f64)>,
    /// Poses in metres, each with its class (`None`: grey).
    pub poses: Vec<(f64, f64, Option<usize>)>,
}

impl PoseMap {
    /// The map of a run over `set`: every pose coloured by its decision, the end points of
    /// every 10th scan (within 30 m) in grey for the walls. `None` when a scan has no pose.
    pub fn of_scans(set: &ScanSet, decisions: impl IntoIterator<Item = usize>) -> Option<PoseMap> {
        let mut map = PoseMap::default();
        for (s, d) in set.scans.iter().zip(decisions) {
            let p = s.pose?;
            map.poses.push((p.x, p.y, Some(d)));
        }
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
        Some(map)
    }
}

struct PoseMapFigure<'a> {
    classes: &'a [String],
    map: &'a PoseMap,
    title: &'a str,
    bounds: (f64, f64, f64, f64),
}

impl Figure for PoseMapFigure<'_> {
    fn draw_on<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
        root.fill(&WHITE).map_err(e)?;
        let (x0, x1, y0, y1) = self.bounds;
        let mut chart = ChartBuilder::on(&root)
            .caption(self.title, (FONT, 18))
            .margin(10)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        let grey = RGBColor(170, 170, 170);
        chart
            .draw_series(self.map.background.iter().map(|&p| Pixel::new(p, grey)))
            .map_err(e)?;
        for c in 0..self.classes.len() {
            let col = colour(Some(c));
            chart
                .draw_series(
                    self.map
                        .poses
                        .iter()
                        .filter(|p| p.2 == Some(c))
                        .map(|&(x, y, _)| Circle::new((x, y), 2, col.filled())),
                )
                .map_err(e)?
                .label(self.classes[c].clone())
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], col.filled()));
        }
        chart
            .draw_series(
                self.map
                    .poses
                    .iter()
                    .filter(|p| p.2.is_none())
                    .map(|&(x, y, _)| Circle::new((x, y), 2, OTHER.filled())),
            )
            .map_err(e)?;
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 14))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(e)?;
        root.present().map_err(e)?;
        Ok(())
    }
}

/// Draws poses coloured by class over a map to `path` (`.png` or `.svg`), 1200 pixels wide,
/// the height following the map's aspect ratio.
pub fn pose_map(path: &Path, classes: &[String], map: &PoseMap, title: &str) -> Result<()> {
    let pts = map
        .background
        .iter()
        .copied()
        .chain(map.poses.iter().map(|p| (p.0, p.1)))
        .filter(|p| p.0.is_finite() && p.1.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (x, y) in pts {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0 > x1 {
        return Err(Error::Plot {
            path: path.to_path_buf(),
            message: "nothing to draw".into(),
        });
    }
    let pad = 0.02 * (x1 - x0).max(y1 - y0).max(1.0);
    let (x0, x1, y0, y1) = (x0 - pad, x1 + pad, y0 - pad, y1 + pad);
    let w = 1200u32;
    let h = ((w as f64 * (y1 - y0) / (x1 - x0)).round() as u32).clamp(300, 2400) + 40;
    render(
        path,
        (w, h),
        &PoseMapFigure {
            classes,
            map,
            title,
            bounds: (x0, x1, y0, y1),
        },
    )
}

/// Writes a `cols x rows` grid of values as a grey PNG (dark = low, light = high), each cell
/// drawn as a square of 24 pixels: the SOM's U-matrix, for instance.
pub fn heatmap(path: &Path, cols: usize, rows: usize, values: &[f32]) -> Result<()> {
    let err = |message: String| Error::Plot {
        path: path.to_path_buf(),
        message,
    };
    if values.len() != cols * rows || values.is_empty() {
        return Err(err(format!(
            "{} values for a {cols}x{rows} grid",
            values.len()
        )));
    }
    const CELL: usize = 24;
    let (lo, hi) = values
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let span = if hi > lo { hi - lo } else { 1.0 };
    let (w, h) = (cols * CELL, rows * CELL);
    let mut buf = vec![0u8; w * h * 3];
    for y in 0..h {
        for x in 0..w {
            let v = values[(y / CELL) * cols + x / CELL];
            let g = (255.0 * (v - lo) / span).round() as u8;
            buf[(y * w + x) * 3..(y * w + x) * 3 + 3].copy_from_slice(&[g, g, g]);
        }
    }
    write_png(path, &buf, w as u32, h as u32)
}

/// Encodes an RGB buffer as PNG and writes it atomically.
fn write_png(path: &Path, rgb: &[u8], w: u32, h: u32) -> Result<()> {
    use image::ImageEncoder;
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(rgb, w, h, image::ExtendedColorType::Rgb8)
        .map_err(|e| Error::Plot {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
    write_atomic(path, &png)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_encode_tracks() {
        assert_eq!(
            runs(&[Some(1), Some(1), None, Some(0)]),
            vec![(0, 2, Some(1)), (2, 3, None), (3, 4, Some(0))]
        );
        assert!(runs(&[]).is_empty());
    }

    #[test]
    fn writes_png_and_svg() {
        let d = tempfile::tempdir().unwrap();
        let classes = vec!["kitchen".to_string(), "bedroom".to_string()];
        let tracks = vec![
            Track {
                name: "ground truth".into(),
                labels: (0..300)
                    .map(|i| {
                        if i < 100 {
                            Some(0)
                        } else if i < 150 {
                            None
                        } else {
                            Some(1)
                        }
                    })
                    .collect(),
            },
            Track {
                name: "filtered".into(),
                labels: (0..300).map(|i| Some(usize::from(i >= 140))).collect(),
            },
        ];
        let png = d.path().join("t.png");
        timeline(&png, &classes, &tracks, "test").unwrap();
        let img = image::open(&png).unwrap().to_rgb8();
        assert_eq!(img.width(), WIDTH);
        // Both class colours appear in the picture.
        let has = |c: RGBColor| img.pixels().any(|p| p.0 == [c.0, c.1, c.2]);
        assert!(has(colour(Some(0))) && has(colour(Some(1))) && has(OTHER));
        let svg = d.path().join("t.svg");
        timeline(&svg, &classes, &tracks, "test").unwrap();
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.contains("<svg") && text.contains("kitchen"));
        assert!(timeline(&d.path().join("t.gif"), &classes, &tracks, "x").is_err());
    }

    #[test]
    fn pose_maps_show_each_class_colour() {
        let d = tempfile::tempdir().unwrap();
        let classes = vec!["room".to_string(), "corridor".to_string()];
        let map = PoseMap {
            background: (0..200).map(|i| (i as f64 * 0.05, 0.0)).collect(),
            poses: (0..40)
                .map(|i| (i as f64 * 0.25, 1.0, Some(i % 2)))
                .collect(),
        };
        let png = d.path().join("m.png");
        pose_map(&png, &classes, &map, "map").unwrap();
        let img = image::open(&png).unwrap().to_rgb8();
        let has = |c: RGBColor| img.pixels().any(|p| p.0 == [c.0, c.1, c.2]);
        assert!(has(colour(Some(0))) && has(colour(Some(1))));
        assert!(pose_map(&png, &classes, &PoseMap::default(), "x").is_err());
    }
}
