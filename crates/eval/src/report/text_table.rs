//! Plain-text tables for the terminal, the same cells as a report's [`super::Section::Table`].

/// A plain-text table: the first column left-aligned, the others right-aligned, two spaces
/// between columns, one line per row after the header.
pub fn text_table(header: &[String], rows: &[Vec<String>]) -> String {
    let widths: Vec<usize> = (0..header.len())
        .map(|j| {
            rows.iter()
                .map(|r| r[j].chars().count())
                .chain([header[j].chars().count()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let line = |cells: &[String]| -> String {
        let mut s = String::new();
        for (j, c) in cells.iter().enumerate() {
            let pad = widths[j] - c.chars().count();
            if j == 0 {
                s.push_str(c);
                s.push_str(&" ".repeat(pad));
            } else {
                s.push_str("  ");
                s.push_str(&" ".repeat(pad));
                s.push_str(c);
            }
        }
        s.push('\n');
        s
    };
    let mut s = line(header);
    for r in rows {
        s.push_str(&line(r));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_are_padded_to_their_widest_cell() {
        let h = vec!["".to_string(), "acc".to_string()];
        let rows = vec![
            vec!["camera".into(), "5.00 %".into()],
            vec!["x".into(), "75.25 %".into()],
        ];
        assert_eq!(
            text_table(&h, &rows),
            "            acc\ncamera   5.00 %\nx       75.25 %\n"
        );
    }
}
