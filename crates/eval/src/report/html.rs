//! The few HTML pieces a report is made of: escaping, tables, and the page around them (one
//! file, its style inline, nothing fetched when it is viewed).

use std::fmt::Write as _;

/// `text` with `& < > " '` escaped, safe inside elements and quoted attributes.
pub fn escape(text: &str) -> String {
    let mut s = String::with_capacity(text.len());
    for ch in text.chars() {
        match ch {
            '&' => s.push_str("&amp;"),
            '<' => s.push_str("&lt;"),
            '>' => s.push_str("&gt;"),
            '"' => s.push_str("&quot;"),
            '\'' => s.push_str("&#39;"),
            c => s.push(c),
        }
    }
    s
}

/// A table with a header row; cells are plain text (escaped here), numeric-looking cells
/// right-aligned.
pub fn table(header: &[String], rows: &[Vec<String>]) -> String {
    let mut s = String::from("<table>\n<thead><tr>");
    for h in header {
        let _ = write!(s, "<th>{}</th>", escape(h));
    }
    s.push_str("</tr></thead>\n<tbody>\n");
    for row in rows {
        s.push_str("<tr>");
        for (i, cell) in row.iter().enumerate() {
            let numeric = i > 0 && looks_numeric(cell);
            let _ = write!(
                s,
                "<td{}>{}</td>",
                if numeric { r#" class="num""# } else { "" },
                escape(cell)
            );
        }
        s.push_str("</tr>\n");
    }
    s.push_str("</tbody>\n</table>\n");
    s
}

fn looks_numeric(cell: &str) -> bool {
    let t = cell.trim_end_matches('%').trim();
    t == "-"
        || (!t.is_empty()
            && t.split(['±', ' '])
                .all(|p| p.is_empty() || p.parse::<f64>().is_ok()))
}

const STYLE: &str = "
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1200px; padding: 0 1em; color: #222; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; }
h2 { font-size: 1.25em; border-bottom: 1px solid #ccc; padding-bottom: 0.2em; margin-top: 2em; }
h3 { font-size: 1.05em; }
.meta { color: #555; font-size: 0.9em; }
code, pre { font-family: ui-monospace, monospace; font-size: 0.9em; background: #f5f5f5; }
pre { padding: 0.8em; overflow-x: auto; white-space: pre-wrap; }
table { border-collapse: collapse; margin: 0.8em 0; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.7em; }
th { background: #f0f0f0; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
.summary { font-size: 1.05em; }
figure { margin: 1em 0; }
figure svg { max-width: 100%; height: auto; display: block; }
figcaption { color: #555; font-size: 0.9em; }
";

/// The page: `title`, a header paragraph of metadata lines, then `body`.
pub fn page(title: &str, meta: &[String], body: &str) -> String {
    let mut s = String::new();
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{}</h1>\n<p class=\"meta\">",
        escape(title),
        escape(title)
    );
    for (i, m) in meta.iter().enumerate() {
        if i > 0 {
            s.push_str("<br>\n");
        }
        s.push_str(m);
    }
    s.push_str("</p>\n");
    s.push_str(body);
    s.push_str("</body>\n</html>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escape_covers_markup_and_quotes() {
        assert_eq!(
            escape(r#"<a href="x">Tom & Jerry's</a>"#),
            "&lt;a href=&quot;x&quot;&gt;Tom &amp; Jerry&#39;s&lt;/a&gt;"
        );
        assert_eq!(escape("kitchen"), "kitchen");
    }

    #[test]
    fn tables_escape_cells_and_align_numbers() {
        let t = table(
            &["class".into(), "accuracy".into()],
            &[
                vec!["<b>".into(), "97.50%".into()],
                vec!["mean".into(), "81.2 ± 3.4%".into()],
                vec!["x".into(), "text".into()],
            ],
        );
        assert!(t.contains("<td>&lt;b&gt;</td><td class=\"num\">97.50%</td>"));
        assert!(t.contains("<td class=\"num\">81.2 ± 3.4%</td>"));
        assert!(t.contains("<td>text</td>"));
        assert_eq!(t.matches("<tr>").count(), 4);
    }
}
