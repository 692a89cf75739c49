//! Checks of trained models read back from a file.
//!
//! Every model here is plain serde data, so decoding a file builds it without its `fit`'s
//! guarantees: a codebook whose centres are not whole rows, a table shorter than its indices,
//! a dimension of zero that later divides. Each model's `validate` re-establishes them through
//! these helpers before the model is used, so that a damaged or hostile file is an error that
//! names what is wrong, never a panic on first use.

use placekit_core::{Error, Result};

/// Checks that `values` are whole rows of `dim` finite numbers, at least one row; returns the
/// number of rows. `what` names the values in the error ("the k-means centres").
pub(crate) fn rows(what: &str, values: &[f32], dim: usize) -> Result<usize> {
    if dim == 0 || values.is_empty() || values.len() % dim != 0 {
        return Err(Error::InvalidData(format!(
            "{what}: {} values do not form rows of dimension {dim}",
            values.len()
        )));
    }
    finite(what, values)?;
    Ok(values.len() / dim)
}

/// Checks that every value is finite.
pub(crate) fn finite<T: Copy + Into<f64>>(what: &str, values: &[T]) -> Result<()> {
    match values.iter().position(|&v| !v.into().is_finite()) {
        Some(i) => Err(Error::InvalidData(format!(
            "{what}: value {i} is not a finite number"
        ))),
        None => Ok(()),
    }
}

/// Checks that a stored length is the one its parts imply.
pub(crate) fn length(what: &str, found: usize, expected: usize) -> Result<()> {
    if found == expected {
        Ok(())
    } else {
        Err(Error::InvalidData(format!(
            "{what}: {found} values where {expected} are expected"
        )))
    }
}
