//! `placekit describe`: an image's (or a scan's) descriptor, for debugging and other tools.

use std::io::Write;

use anyhow::Result;
use placekit::vision::decode::ImageLoader;
use placekit::{model_file, Describer, Description};

use crate::args::{DescribeCmd, VectorFormat};
use crate::usage::usage;

pub(crate) fn describe(c: DescribeCmd) -> Result<()> {
    if !c.laser.laser_log.is_empty() {
        return crate::laser::describe(&c);
    }
    let model = c.model.as_deref().map(model_file::load).transpose()?;
    let (loader, mut describer) = match &model {
        Some(m) => (m.image_loader().clone(), m.describer()?),
        None => (
            ImageLoader::default(),
            Describer::new(&c.descriptor.descriptor()?)?,
        ),
    };
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let mut header_written = false;
    for path in &c.images {
        let d = describer.describe_file(&loader, path)?;
        let codewords = match &model {
            Some(m) if !matches!(m.quantizer(), placekit::Quantizer::Features(_)) => {
                Some(m.encode(&d)?)
            }
            _ => None,
        };
        let sparse_values: Vec<f32>;
        let (windows, bins, values): (usize, usize, &[f32]) = match &d {
            Description::Spatial(s) => (s.windows(), s.bins(), s.as_slice()),
            Description::Global(v) => (1, v.len(), v.as_slice()),
            Description::Sparse(cells) => {
                sparse_values = cells.iter().map(|&(_, v)| v).collect();
                (1, cells.len(), &sparse_values)
            }
            Description::Parts(_) => {
                return Err(usage(
                    "describe prints one descriptor: describe each part of the combination",
                ))
            }
        };
        let cells: Option<Vec<u32>> = match &d {
            Description::Sparse(c) => Some(c.iter().map(|&(i, _)| i).collect()),
            _ => None,
        };
        match c.format {
            VectorFormat::Json => {
                let v = serde_json::json!({
                    "path": path.to_string_lossy(),
                    "windows": windows,
                    "bins": bins,
                    "values": values,
                    "cells": cells,
                    "codewords": codewords,
                });
                serde_json::to_writer(&mut out, &v)?;
                writeln!(out)?;
            }
            VectorFormat::Csv => {
                if !header_written {
                    header_written = true;
                    write!(out, "path")?;
                    match &cells {
                        Some(_) => write!(out, ",cell:value...")?,
                        None => (0..values.len()).try_for_each(|i| write!(out, ",value_{i}"))?,
                    }
                    for i in 0..codewords.as_ref().map_or(0, Vec::len) {
                        write!(out, ",codeword_{i}")?;
                    }
                    writeln!(out)?;
                }
                write!(out, "{}", crate::output::csv_field(&path.to_string_lossy()))?;
                match &cells {
                    Some(cells) => {
                        for (c, v) in cells.iter().zip(values) {
                            write!(out, ",{c}:{v}")?;
                        }
                    }
                    None => {
                        for v in values {
                            write!(out, ",{v}")?;
                        }
                    }
                }
                for w in codewords.iter().flatten() {
                    write!(out, ",{w}")?;
                }
                writeln!(out)?;
            }
        }
    }
    out.flush()?;
    Ok(())
}
