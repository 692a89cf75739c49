//! `placekit describe-model`: a model file's description, its configuration, its U-matrix,
//! or the file upgraded to the current format.

use anyhow::Result;
use placekit::{model_file, summary};

use crate::args::DescribeModelCmd;
use crate::usage::usage;

pub(crate) fn describe_model(c: DescribeModelCmd) -> Result<()> {
    let bytes = model_file::read_bytes(&c.model)?;
    let m = model_file::from_bytes(&bytes, &c.model)?;
    if let Some(out) = &c.upgrade {
        model_file::save(&m, out)?;
        outln!(
            "wrote {} (format version {}) from {} (format version {})",
            out.display(),
            model_file::FORMAT_VERSION,
            c.model.display(),
            model_file::format_version(&bytes).unwrap_or(model_file::FORMAT_VERSION)
        );
        return Ok(());
    }
    if c.config {
        let text = m.provenance().config.as_deref().ok_or_else(|| {
            anyhow::anyhow!(
                "{}: no training configuration recorded (models of format 4 and older, or trained through the library without one)",
                c.model.display()
            )
        })?;
        out!("{text}");
        return Ok(());
    }
    out!("{}", summary::model_file(&m, &c.model, &bytes));
    if let Some(path) = &c.umatrix {
        let placekit::Quantizer::Som { som, .. } = m.quantizer() else {
            return Err(usage("--umatrix needs a model with a SOM codebook"));
        };
        placekit::eval::plot::heatmap(path, som.side(), som.side(), &som.u_matrix())?;
        outln!("U-matrix        written to {}", path.display());
    }
    Ok(())
}
