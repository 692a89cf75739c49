//! The confusion matrix as an SVG heatmap: one square per (truth, prediction) pair, its
//! colour the fraction of the truth's frames (row-normalised, so a rare class reads as
//! clearly as a common one), its count written in it; the diagonal is outlined.

use std::fmt::Write as _;

use super::html::escape;

const CELL: usize = 44;
const FONT_SIZE: usize = 13;

/// Width in pixels of a class-name label of `len` characters.
fn label_width(len: usize) -> usize {
    (len * 8).clamp(40, 260)
}

/// The heatmap of `confusion` (rows truth, columns prediction, in `classes` order), as
/// [`Report`](crate::metrics::Report) and [`GroupedReport`](crate::protocol::GroupedReport)
/// hold it.
pub fn confusion_svg(classes: &[String], confusion: &[Vec<u64>]) -> String {
    let n = classes.len();
    let longest = classes.iter().map(|c| c.chars().count()).max().unwrap_or(1);
    let left = label_width(longest) + 16;
    let top = label_width(longest) + 16;
    // The column labels lean right (60 degrees up): half their length sticks out past the
    // last column; the caption below needs about 430 pixels.
    let w = (left + n * CELL + label_width(longest) / 2 + 10).max(left + 430);
    let h = top + n * CELL + 40;
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" role="img" font-family="sans-serif" font-size="{FONT_SIZE}">"#
    );
    let _ = write!(
        s,
        r#"<title>confusion matrix, rows: truth, columns: prediction</title><rect width="{w}" height="{h}" fill="white"/>"#
    );
    for (t, row) in confusion.iter().enumerate() {
        let total: u64 = row.iter().sum();
        let y = top + t * CELL;
        let _ = write!(
            s,
            r#"<text x="{}" y="{}" text-anchor="end" dominant-baseline="middle">{}</text>"#,
            left - 6,
            y + CELL / 2,
            escape(&classes[t])
        );
        for (p, &count) in row.iter().enumerate() {
            let x = left + p * CELL;
            let frac = if total > 0 {
                count as f64 / total as f64
            } else {
                0.0
            };
            let (r, g, b) = shade(frac);
            let _ = write!(
                s,
                r#"<rect x="{x}" y="{y}" width="{CELL}" height="{CELL}" fill="rgb({r},{g},{b})" stroke="{}" stroke-width="{}"><title>truth {}, predicted {}: {count} of {total} ({:.1}%)</title></rect>"#,
                if t == p { "#222" } else { "#ddd" },
                if t == p { 2 } else { 1 },
                escape(&classes[t]),
                escape(&classes[p]),
                100.0 * frac
            );
            if count > 0 {
                let _ = write!(
                    s,
                    r#"<text x="{}" y="{}" text-anchor="middle" dominant-baseline="middle" fill="{}">{count}</text>"#,
                    x + CELL / 2,
                    y + CELL / 2,
                    if frac > 0.55 { "white" } else { "black" }
                );
            }
        }
    }
    for (p, name) in classes.iter().enumerate() {
        let x = left + p * CELL + CELL / 2;
        let _ = write!(
            s,
            r#"<text transform="translate({x},{}) rotate(-60)" text-anchor="start" dominant-baseline="middle">{}</text>"#,
            top - 6,
            escape(name)
        );
    }
    let _ = write!(
        s,
        r#"<text x="{left}" y="{}">rows: truth; columns: prediction; colour: fraction of the row</text></svg>"#,
        top + n * CELL + 24
    );
    s
}

/// White (0) to dark blue (1).
fn shade(frac: f64) -> (u8, u8, u8) {
    let f = frac.clamp(0.0, 1.0);
    let mix = |a: f64, b: f64| (a + (b - a) * f).round() as u8;
    (mix(255.0, 8.0), mix(255.0, 48.0), mix(255.0, 107.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::{Confusion, Report};
    use placekit_core::ClassSet;

    fn report() -> Report {
        let classes = ClassSet::new(vec!["kitchen".into(), "bed & room".into()]).unwrap();
        let mut c = Confusion::new(classes);
        for _ in 0..3 {
            c.add(0, 0);
        }
        c.add(0, 1);
        c.add(1, 1);
        c.report()
    }

    #[test]
    fn one_square_per_pair_with_its_count_and_escaped_names() {
        let r = report();
        let svg = confusion_svg(&r.classes, &r.confusion);
        assert_eq!(svg.matches("<rect x=").count(), 4);
        assert!(svg.contains("truth kitchen, predicted bed &amp; room: 1 of 4 (25.0%)"));
        assert!(svg.contains("truth bed &amp; room, predicted bed &amp; room: 1 of 1 (100.0%)"));
        assert!(!svg.contains("bed & room"));
        // Three non-zero cells carry their count; the empty one none.
        assert_eq!(
            svg.matches(r#"dominant-baseline="middle" fill="#).count(),
            3
        );
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>"));
    }

    #[test]
    fn shade_runs_from_white_to_dark_blue() {
        assert_eq!(shade(0.0), (255, 255, 255));
        assert_eq!(shade(1.0), (8, 48, 107));
        assert_eq!(shade(7.0), shade(1.0));
    }
}
