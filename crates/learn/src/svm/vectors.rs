//! Training and support vectors, dense or sparse, in one container.
//!
//! Dense rows suit CENTRIST, GIST and PCA outputs; sparse rows (sorted `(index, value)` pairs)
//! suit composed receptive-field histograms, whose 28^6 cells are almost all empty (Pronobis
//! et al. 2006, Sec. III-A). Kernels read either through [`VectorRef`].

use placekit_core::{Error, Result};
use serde::{Deserialize, Serialize};

/// One vector, borrowed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum VectorRef<'a> {
    /// All `dim` values.
    Dense(&'a [f32]),
    /// Non-zero entries, indices strictly increasing.
    Sparse {
        /// Indices of the non-zero entries.
        indices: &'a [u32],
        /// Their values.
        values: &'a [f32],
    },
}

impl VectorRef<'_> {
    /// The stored values (all of them when dense, the non-zero ones when sparse).
    pub fn values(&self) -> &[f32] {
        match self {
            VectorRef::Dense(v) => v,
            VectorRef::Sparse { values, .. } => values,
        }
    }
}

/// Rows of a common dimension, all dense or all sparse.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Vectors {
    /// `len x dim` values, row-major.
    Dense {
        /// The dimension.
        dim: usize,
        /// The values.
        #[serde(deserialize_with = "placekit_core::tensor_field::deserialize")]
        values: Vec<f32>,
    },
    /// Compressed rows: row `i` is `indices/values[offsets[i]..offsets[i + 1]]`.
    Sparse {
        /// The dimension (every index is below it).
        dim: usize,
        /// Row starts, `len + 1` of them.
        #[serde(deserialize_with = "placekit_core::tensor_field::deserialize")]
        offsets: Vec<usize>,
        /// Column indices, increasing within a row.
        #[serde(deserialize_with = "placekit_core::tensor_field::deserialize")]
        indices: Vec<u32>,
        /// Values.
        #[serde(deserialize_with = "placekit_core::tensor_field::deserialize")]
        values: Vec<f32>,
    },
}

impl Vectors {
    /// Dense rows from a row-major buffer.
    pub fn dense(dim: usize, values: Vec<f32>) -> Result<Vectors> {
        let v = Vectors::Dense { dim, values };
        v.validate()?;
        Ok(v)
    }

    /// Sparse rows from `(index, value)` lists (each sorted by index, no repeats).
    pub fn sparse<'a, I>(dim: usize, rows: I) -> Result<Vectors>
    where
        I: IntoIterator<Item = &'a [(u32, f32)]>,
    {
        let (mut offsets, mut indices, mut values) = (vec![0], Vec::new(), Vec::new());
        for (r, row) in rows.into_iter().enumerate() {
            for (k, &(i, v)) in row.iter().enumerate() {
                if i as usize >= dim || (k > 0 && row[k - 1].0 >= i) {
                    return Err(Error::InvalidData(format!(
                        "sparse row {r}: index {i} out of order or not below the dimension {dim}"
                    )));
                }
                indices.push(i);
                values.push(v);
            }
            offsets.push(indices.len());
        }
        let v = Vectors::Sparse {
            dim,
            offsets,
            indices,
            values,
        };
        v.check_finite()?;
        Ok(v)
    }

    fn check_finite(&self) -> Result<()> {
        let values = match self {
            Vectors::Dense { values, .. } | Vectors::Sparse { values, .. } => values,
        };
        if let Some(p) = values.iter().position(|v| !v.is_finite()) {
            return Err(Error::InvalidData(format!(
                "feature vector {} contains NaN or infinite values",
                self.row_of_value(p)
            )));
        }
        Ok(())
    }

    /// Checks the layout (of [`Vectors::dense`]'s input, and of vectors read from a model
    /// file, which come through neither constructor): rows of the dimension, sparse offsets
    /// from 0 rising to the number of entries, indices increasing and below the dimension,
    /// finite values.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(Error::InvalidData(m));
        match self {
            Vectors::Dense { dim, values } => {
                if *dim == 0 || values.len() % dim != 0 {
                    return bad(format!(
                        "{} values do not form rows of dimension {dim}",
                        values.len()
                    ));
                }
            }
            Vectors::Sparse {
                dim,
                offsets,
                indices,
                values,
            } => {
                if offsets.first() != Some(&0)
                    || offsets.last() != Some(&indices.len())
                    || indices.len() != values.len()
                    || offsets.windows(2).any(|w| w[0] > w[1])
                {
                    return bad("sparse row offsets do not match the entries".into());
                }
                let row_ok = |w: &[usize]| {
                    let row = &indices[w[0]..w[1]];
                    row.iter().all(|&i| (i as usize) < *dim) && row.windows(2).all(|p| p[0] < p[1])
                };
                if !offsets.windows(2).all(row_ok) {
                    return bad(format!(
                        "sparse indices out of order or not below the dimension {dim}"
                    ));
                }
            }
        }
        self.check_finite()
    }

    fn row_of_value(&self, p: usize) -> usize {
        match self {
            Vectors::Dense { dim, .. } => p / dim,
            Vectors::Sparse { offsets, .. } => offsets.partition_point(|&o| o <= p) - 1,
        }
    }

    /// The number of rows.
    pub fn len(&self) -> usize {
        match self {
            Vectors::Dense { dim, values } => values.len().checked_div(*dim).unwrap_or(0),
            Vectors::Sparse { offsets, .. } => offsets.len().saturating_sub(1),
        }
    }

    /// True without rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The dimension.
    pub fn dim(&self) -> usize {
        match self {
            Vectors::Dense { dim, .. } | Vectors::Sparse { dim, .. } => *dim,
        }
    }

    /// Row `i`.
    pub fn row(&self, i: usize) -> VectorRef<'_> {
        match self {
            Vectors::Dense { dim, values } => VectorRef::Dense(&values[i * dim..(i + 1) * dim]),
            Vectors::Sparse {
                offsets,
                indices,
                values,
                ..
            } => {
                let r = offsets[i]..offsets[i + 1];
                VectorRef::Sparse {
                    indices: &indices[r.clone()],
                    values: &values[r],
                }
            }
        }
    }

    /// The rows `rows`, in that order, as a new container.
    pub fn select(&self, rows: &[usize]) -> Vectors {
        match self {
            Vectors::Dense { dim, values } => Vectors::Dense {
                dim: *dim,
                values: rows
                    .iter()
                    .flat_map(|&i| values[i * dim..(i + 1) * dim].iter().copied())
                    .collect(),
            },
            Vectors::Sparse {
                dim,
                offsets,
                indices,
                values,
            } => {
                let (mut o, mut ix, mut vs) = (vec![0], Vec::new(), Vec::new());
                for &i in rows {
                    ix.extend_from_slice(&indices[offsets[i]..offsets[i + 1]]);
                    vs.extend_from_slice(&values[offsets[i]..offsets[i + 1]]);
                    o.push(ix.len());
                }
                Vectors::Sparse {
                    dim: *dim,
                    offsets: o,
                    indices: ix,
                    values: vs,
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_select_and_bad_input() {
        let d = Vectors::dense(2, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]).unwrap();
        assert_eq!(d.len(), 3);
        assert_eq!(d.select(&[2, 0]).row(0), VectorRef::Dense(&[5.0, 6.0]));
        let rows: Vec<Vec<(u32, f32)>> = vec![vec![(0, 1.0), (7, 2.0)], vec![], vec![(3, 1.5)]];
        let s = Vectors::sparse(8, rows.iter().map(|r| r.as_slice())).unwrap();
        assert_eq!(s.len(), 3);
        assert_eq!(
            s.select(&[2, 1]).row(0),
            VectorRef::Sparse {
                indices: &[3],
                values: &[1.5]
            }
        );
        assert!(s.row(1).values().is_empty());
        let bad = [vec![(3u32, 1.0f32), (3, 2.0)]];
        assert!(Vectors::sparse(8, bad.iter().map(|r| r.as_slice())).is_err());
        let out = [vec![(8u32, 1.0f32)]];
        assert!(Vectors::sparse(8, out.iter().map(|r| r.as_slice())).is_err());
        let e = Vectors::dense(2, vec![1.0, f32::NAN, 0.0, 0.0]).unwrap_err();
        assert!(e.to_string().contains("vector 0"), "{e}");
        assert!(Vectors::dense(3, vec![0.0; 4]).is_err());
    }
}
