//! A run's answers as lines, one per frame, the format `placekit classify` prints and other
//! tools read: CSV (`frame,path,label,predicted,posterior,filtered,filtered_posterior,status`)
//! or JSON lines with the full posteriors and the class names they follow. A frame without an
//! answer (an unreadable image, a message that does not decode) is a line of status `error`.

use std::io::{Result, Write};
use std::path::Path;

use placekit_core::ClassSet;
use serde::Serialize;

use crate::stream::FrameOutput;

/// The line format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum FrameFormat {
    /// frame,path,label,predicted,posterior,filtered,filtered_posterior,status
    Csv,
    /// One JSON object per line, with full posteriors and the class names they follow.
    Jsonl,
}

/// Writes one line per frame: its answer (status `ok`), or why it has none (status `error`:
/// an unreadable image, a path that is not UTF-8); a JSON line names the classes of its
/// posterior arrays.
pub struct FrameWriter<W: Write> {
    out: W,
    format: FrameFormat,
    classes: ClassSet,
    rooms: bool,
}

/// Where a frame was on a segmented map (`classify --rooms`): the room the robot is in, the
/// room's category from the frames seen in it so far, and whether this frame entered it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RoomColumns {
    /// The room's id.
    pub room: Option<u32>,
    /// Its category so far.
    pub room_category: Option<String>,
    /// That category's confidence.
    pub room_confidence: Option<f64>,
    /// `entered room B from room A` (or `entered room B`) when this frame crossed into it.
    pub event: Option<String>,
}

impl RoomColumns {
    /// The columns of one tracker step (`classes` names the categories).
    pub fn of(step: &placekit_map::room_category::RoomStep, classes: &ClassSet) -> RoomColumns {
        RoomColumns {
            room: step.room,
            room_category: step
                .category
                .as_ref()
                .map(|c| classes.name(c.class).to_string()),
            room_confidence: step.category.as_ref().map(|c| c.confidence),
            event: match (step.entered_from, step.room) {
                (Some(Some(a)), Some(b)) => Some(format!("entered room {b} from room {a}")),
                (Some(None), Some(b)) => Some(format!("entered room {b}")),
                _ => None,
            },
        }
    }
}

#[derive(Serialize)]
struct FrameLine<'a> {
    frame: usize,
    path: &'a str,
    status: &'static str,
    label: Option<&'a str>,
    predicted: &'a str,
    posterior: f64,
    filtered: &'a str,
    filtered_posterior: f64,
    classes: &'a [String],
    posteriors: Vec<f64>,
    filtered_posteriors: Vec<f64>,
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    room: Option<&'a RoomColumns>,
}

#[derive(Serialize)]
struct ErrorLine<'a> {
    frame: usize,
    path: &'a str,
    status: &'static str,
    error: &'a str,
}

impl<W: Write> FrameWriter<W> {
    /// A writer to `out` (the CSV header written at once).
    pub fn new(out: W, format: FrameFormat, classes: ClassSet) -> Result<Self> {
        FrameWriter::with_rooms(out, format, classes, false)
    }

    /// A writer whose lines carry [`RoomColumns`] too when `rooms` (CSV: `room`,
    /// `room_category`, `room_confidence`, `event` after `status`).
    pub fn with_rooms(
        mut out: W,
        format: FrameFormat,
        classes: ClassSet,
        rooms: bool,
    ) -> Result<Self> {
        if format == FrameFormat::Csv {
            writeln!(
                out,
                "frame,path,label,predicted,posterior,filtered,filtered_posterior,status{}",
                if rooms {
                    ",room,room_category,room_confidence,event"
                } else {
                    ""
                }
            )?;
        }
        Ok(FrameWriter {
            out,
            format,
            classes,
            rooms,
        })
    }

    /// A frame's answer: its number, its path (or name), its label when known.
    pub fn write(
        &mut self,
        frame: usize,
        path: &Path,
        label: Option<&str>,
        o: &FrameOutput,
    ) -> Result<()> {
        self.write_in_room(frame, path, label, o, None)
    }

    /// [`FrameWriter::write`] with the frame's room (a writer made [`FrameWriter::with_rooms`]).
    pub fn write_in_room(
        &mut self,
        frame: usize,
        path: &Path,
        label: Option<&str>,
        o: &FrameOutput,
        room: Option<&RoomColumns>,
    ) -> Result<()> {
        let p = path.to_string_lossy();
        match self.format {
            FrameFormat::Csv => {
                write!(
                    self.out,
                    "{frame},{},{},{},{:.6},{},{:.6},ok",
                    csv_field(&p),
                    csv_field(label.unwrap_or("")),
                    self.classes.name(o.predicted),
                    o.log_posterior[o.predicted].exp(),
                    self.classes.name(o.filtered),
                    o.filtered_log_posterior[o.filtered].exp()
                )?;
                self.room_fields(room)?;
            }
            FrameFormat::Jsonl => {
                let line = FrameLine {
                    frame,
                    path: &p,
                    status: "ok",
                    label,
                    predicted: self.classes.name(o.predicted),
                    posterior: o.log_posterior[o.predicted].exp(),
                    filtered: self.classes.name(o.filtered),
                    filtered_posterior: o.filtered_log_posterior[o.filtered].exp(),
                    classes: self.classes.names(),
                    posteriors: o.posterior(),
                    filtered_posteriors: o.filtered_posterior(),
                    room,
                };
                serde_json::to_writer(&mut self.out, &line)?;
                writeln!(self.out)?;
            }
        }
        Ok(())
    }

    /// A frame without an answer: its number, its path as given and the error.
    pub fn write_error(&mut self, frame: usize, path: &str, error: &str) -> Result<()> {
        match self.format {
            FrameFormat::Csv => {
                write!(
                    self.out,
                    "{frame},{},,,,,,{}",
                    csv_field(path),
                    csv_field(&format!("error: {error}"))
                )?;
                self.room_fields(None)?;
            }
            FrameFormat::Jsonl => {
                let line = ErrorLine {
                    frame,
                    path,
                    status: "error",
                    error,
                };
                serde_json::to_writer(&mut self.out, &line)?;
                writeln!(self.out)?;
            }
        }
        Ok(())
    }

    /// The CSV room fields (empty without a room) and the line's end.
    fn room_fields(&mut self, room: Option<&RoomColumns>) -> Result<()> {
        if self.rooms {
            let r = room.cloned().unwrap_or(RoomColumns {
                room: None,
                room_category: None,
                room_confidence: None,
                event: None,
            });
            write!(
                self.out,
                ",{},{},{},{}",
                r.room.map(|v| v.to_string()).unwrap_or_default(),
                csv_field(r.room_category.as_deref().unwrap_or("")),
                r.room_confidence
                    .map(|v| format!("{v:.6}"))
                    .unwrap_or_default(),
                csv_field(r.event.as_deref().unwrap_or(""))
            )?;
        }
        writeln!(self.out)
    }

    /// Flushes the underlying writer.
    pub fn flush(&mut self) -> Result<()> {
        self.out.flush()
    }
}

/// `s` as one CSV field (quoted when it holds a comma, a quote or a newline).
pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn output() -> FrameOutput {
        FrameOutput {
            predicted: 1,
            log_posterior: vec![0.25f64.ln(), 0.75f64.ln()],
            filtered: 0,
            filtered_log_posterior: vec![0.6f64.ln(), 0.4f64.ln()],
        }
    }

    fn classes() -> ClassSet {
        ClassSet::new(vec!["kitchen".into(), "office".into()]).unwrap()
    }

    #[test]
    fn csv_lines_quote_their_fields_and_say_their_status() {
        let mut w = FrameWriter::new(Vec::new(), FrameFormat::Csv, classes()).unwrap();
        w.write(0, Path::new("a,b.png"), Some("office"), &output())
            .unwrap();
        w.write_error(1, "c\"d.png", "cannot decode").unwrap();
        let text = String::from_utf8(w.out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines,
            [
                "frame,path,label,predicted,posterior,filtered,filtered_posterior,status",
                "0,\"a,b.png\",office,office,0.750000,kitchen,0.600000,ok",
                "1,\"c\"\"d.png\",,,,,,error: cannot decode",
            ]
        );
    }

    #[test]
    fn json_lines_carry_the_full_posteriors_and_their_classes() {
        let mut w = FrameWriter::new(Vec::new(), FrameFormat::Jsonl, classes()).unwrap();
        w.write(3, Path::new("x.png"), None, &output()).unwrap();
        w.write_error(4, "y.png", "gone").unwrap();
        let text = String::from_utf8(w.out).unwrap();
        let lines: Vec<serde_json::Value> = text
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        assert_eq!(lines[0]["frame"], 3);
        assert_eq!(lines[0]["status"], "ok");
        assert_eq!(lines[0]["predicted"], "office");
        assert_eq!(
            lines[0]["classes"],
            serde_json::json!(["kitchen", "office"])
        );
        let p = lines[0]["filtered_posteriors"].as_array().unwrap();
        assert!((p[0].as_f64().unwrap() - 0.6).abs() < 1e-12);
        assert_eq!(lines[1]["status"], "error");
        assert_eq!(lines[1]["error"], "gone");
    }
}
