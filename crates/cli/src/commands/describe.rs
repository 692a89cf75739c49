//! `placekit describe`: an image's (or a scan's) descriptor, for debugging and other tools.

use std::io::Write;

use anyhow::{Context, Result};
use placekit::vision::decode::ImageLoader;
use placekit::{model_file, Describer, Description};

use crate::args::{DescribeCmd, VectorFormat};
use crate::usage::usage;

pub(crate) fn describe(c: DescribeCmd, bars: &crate::progress::Bars) -> Result<()> {
    if !c.laser.laser_log.is_empty() {
        return describe_scans(&c, bars);
    }
    let model = c.model.as_deref().map(model_file::load).transpose()?;
    let (loader, mut describer) = match &model {
        Some(m) => (m.image_loader().clone(), m.describer()?),
        None => (
            ImageLoader::default(),
            Describer::new(&c.descriptor.descriptor()?)?,
        ),
    };
    let mut out = crate::output::stdout();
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

/// `describe --laser-log`: the features of every scan, CSV with a header (through the
/// model's describer, as classification sees them); with `--picture`, a HoC's parts drawn.
fn describe_scans(c: &DescribeCmd, bars: &crate::progress::Bars) -> Result<()> {
    let set = c.laser.read(bars)?;
    let mut d = c.descriptor.clone();
    d.descriptor
        .get_or_insert(placekit::spec::DescriptorChoice::Mozos);
    let descriptor = match &c.model {
        Some(m) => model_file::load(m)?.descriptor().clone(),
        None => d.descriptor()?,
    };
    if let (
        Some(path),
        placekit::Descriptor::Hoc {
            params, library, ..
        },
    ) = (&c.picture, &descriptor)
    {
        let scan = set
            .scans
            .get(c.scan)
            .ok_or_else(|| usage(format!("--scan {}: there are {} scans", c.scan, set.len())))?;
        let layer = params.layer.max(1);
        let parts = library.infer(scan, layer)?;
        let extent = if params.long_range { 10.0 } else { 5.6 };
        let title = format!("layer {layer}: {} parts in scan {}", parts.len(), c.scan);
        placekit::eval::parts_figure::scan_parts_figure(
            path, library, scan, &parts, extent, &title,
        )?;
        outln!("{title}; drew {}", path.display());
        return Ok(());
    }
    let names = descriptor.value_names().ok_or_else(|| {
        usage("describe --laser-log prints laser features: use --descriptor mozos or hoc")
    })?;
    let mut describer = Describer::new(&descriptor)?;
    let mut out = crate::output::stdout();
    writeln!(out, "scan,time,label,{}", names.join(","))?;
    for (i, s) in set.scans.iter().enumerate() {
        let v = match describer.describe_scan(s) {
            Ok(Description::Global(v)) => v,
            Ok(_) => return Err(anyhow::anyhow!("scan {i}: not one feature vector")),
            Err(e) => {
                Err(e).with_context(|| format!("scan {i} of {}", set.groups[set.group[i]]))?
            }
        };
        write!(
            out,
            "{i},{},{}",
            s.timestamp,
            set.labels[i].as_deref().unwrap_or("")
        )?;
        for x in v {
            write!(out, ",{x}")?;
        }
        writeln!(out)?;
    }
    out.flush()?;
    Ok(())
}
