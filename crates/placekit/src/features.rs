//! The feature vector a discriminative classifier sees: a description, optionally reduced by
//! PCA block by block and standardised, as the CENTRIST journal paper prepares spatial-pyramid
//! CENTRIST for its SVM (Wu & Rehg, PAMI 2011, Sec. 4.3: 40 principal components per block;
//! each block's vector to zero mean and unit norm).
//!
//! Before all that, each value may be raised to a power with its sign kept, x -> sign(x) |x|^p
//! (placekit's addition, not the journal paper's): with p = 0.5 on a histogram this is the
//! Hellinger (square-root) map, under which the Euclidean distance of an RBF or linear kernel
//! becomes the Hellinger distance (Arandjelović & Zisserman 2012, RootSIFT; Perronnin, Sánchez
//! & Mensink 2010, power normalisation). It damps the few large bins (flat regions, long
//! edges) that dominate a census histogram.
//!
//! Blocks are the descriptor's own (the pyramid's 31 blocks, spatial CENTRIST's sub-windows,
//! one block for a global descriptor); PCA is fitted per block position on the training
//! descriptions. A sparse description (CRFH) passes through unchanged: it is a histogram
//! for the χ² kernel, with nothing to project. A combination maps each part with its own
//! settings and concatenates the results (each part times its weight; sparse if any part
//! is), so that one kernel reads them all or a sum of kernels reads each part's range.

use placekit_core::{Error, Result};
use placekit_learn::pca::{Components, Pca};
use placekit_learn::svm::{VectorRef, Vectors};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::describe::{Description, Descriptor};

/// How descriptions become feature vectors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct FeatureSpec {
    /// First, every value x to sign(x) |x|^p (0.5: the Hellinger map of a histogram). By
    /// default, none.
    pub power: Option<f32>,
    /// Principal components kept per block (the journal paper: 40). By default, none.
    pub block_pca: Option<usize>,
    /// Each block to zero mean and unit L2 norm before the PCA. By default, off.
    pub standardise_input: bool,
    /// Each block to zero mean and unit L2 norm (after the PCA). By default, off.
    pub standardise: bool,
    /// Finally, every dimension mapped linearly to [-1, 1] over the training set (libsvm's
    /// `svm-scale`, Hsu, Chang & Lin's practical guide). By default, off.
    pub scale: bool,
    /// A combination's per-part settings, in part order (missing ones: the defaults).
    #[serde(deserialize_with = "placekit_core::nesting::deserialize_nested")]
    pub parts: Vec<FeatureSpec>,
    /// A combination's per-part weights on the concatenated values (missing ones: 1).
    pub part_weights: Vec<f32>,
}

/// The fitted transform.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FeatureMap {
    pub(crate) spec: FeatureSpec,
    pub(crate) blocks: usize,
    pub(crate) block_len: usize,
    /// One projection per block position (empty without PCA).
    pub(crate) pcas: Vec<Pca>,
    /// The dimension of a sparse description (0 for dense ones).
    pub(crate) sparse_dim: usize,
    /// Per dimension (offset, factor): x' = (x - offset) * factor (empty without scaling).
    pub(crate) scaling: Vec<(f32, f32)>,
    /// A combination's parts.
    #[serde(deserialize_with = "placekit_core::nesting::deserialize_nested")]
    pub(crate) parts: Vec<FeatureMap>,
    /// Their weights.
    pub(crate) weights: Vec<f32>,
}

/// A combination's feature vector.
enum Combined {
    Dense(Vec<f32>),
    Sparse(Vec<u32>, Vec<f32>),
}

/// x -> sign(x) |x|^p for every value.
fn signed_power(v: &mut [f32], p: f32) {
    v.iter_mut().for_each(|x| *x = x.signum() * x.abs().powf(p));
}

/// Whether a block is changed before its PCA (power map, input standardisation).
fn prepares_input(spec: &FeatureSpec) -> bool {
    spec.power.is_some() || spec.standardise_input
}

/// What a block goes through before its PCA: the power map, then input standardisation.
fn prepare_input(spec: &FeatureSpec, block: &mut [f32]) {
    if let Some(p) = spec.power {
        signed_power(block, p);
    }
    if spec.standardise_input {
        standardise(block);
    }
}

fn standardise(v: &mut [f32]) {
    let mean = v.iter().map(|&x| x as f64).sum::<f64>() / v.len() as f64;
    v.iter_mut().for_each(|x| *x -= mean as f32);
    let norm = v.iter().map(|&x| (x as f64).powi(2)).sum::<f64>().sqrt();
    if norm > 0.0 {
        v.iter_mut().for_each(|x| *x = (*x as f64 / norm) as f32);
    }
}

impl FeatureMap {
    /// Fits the per-block projections on training descriptions.
    pub fn fit(
        spec: &FeatureSpec,
        descriptor: &Descriptor,
        descriptions: &[Description],
    ) -> Result<FeatureMap> {
        Ok(FeatureMap::fit_inner(spec, descriptor, descriptions)?.0)
    }

    /// [`FeatureMap::fit`], and the training descriptions' feature vectors (computed once:
    /// scaling already maps every training description to fit its ranges).
    pub fn fit_vectors(
        spec: &FeatureSpec,
        descriptor: &Descriptor,
        descriptions: &[Description],
    ) -> Result<(FeatureMap, Vectors)> {
        let (fm, scaled) = FeatureMap::fit_inner(spec, descriptor, descriptions)?;
        let x = match scaled {
            Some(rows) => Vectors::dense(fm.dim(), rows)?,
            None => fm.vectors(descriptions)?,
        };
        Ok((fm, x))
    }

    /// The fit, and with scaling the scaled training vectors (row-major).
    fn fit_inner(
        spec: &FeatureSpec,
        descriptor: &Descriptor,
        descriptions: &[Description],
    ) -> Result<(FeatureMap, Option<Vec<f32>>)> {
        let (blocks, block_len) = descriptor.blocks();
        if let Descriptor::Combination(parts) = descriptor {
            if spec.power.is_some() {
                return Err(Error::param(
                    "power",
                    "a combination maps each part with the part's own settings: set the power in `parts`",
                ));
            }
            let maps = parts
                .iter()
                .enumerate()
                .map(|(i, part)| {
                    let own = crate::describe::part_of_each(descriptions, parts.len(), i)
                        .ok_or_else(|| {
                            Error::InvalidData(
                                "descriptions were computed with other settings".into(),
                            )
                        })?;
                    FeatureMap::fit(&spec.parts.get(i).cloned().unwrap_or_default(), part, &own)
                })
                .collect::<Result<Vec<_>>>()?;
            let weights = (0..parts.len())
                .map(|i| spec.part_weights.get(i).copied().unwrap_or(1.0))
                .collect();
            return Ok((
                FeatureMap {
                    spec: spec.clone(),
                    blocks: 0,
                    block_len: 0,
                    pcas: Vec::new(),
                    sparse_dim: 0,
                    scaling: Vec::new(),
                    parts: maps,
                    weights,
                },
                None,
            ));
        }
        if let Some(p) = spec.power {
            if !(p.is_finite() && p > 0.0) {
                return Err(Error::param(
                    "power",
                    format!("{p}: the exponent must be finite and above 0"),
                ));
            }
        }
        if let Descriptor::Crfh(_) = descriptor {
            if spec.block_pca.is_some()
                || spec.standardise
                || spec.standardise_input
                || spec.scale
                || spec.power.is_some()
            {
                return Err(Error::param(
                    "features",
                    "a CRFH is a sparse histogram for the χ² kernel: no power, PCA or standardisation",
                ));
            }
            return Ok((
                FeatureMap {
                    spec: spec.clone(),
                    blocks: 1,
                    block_len: 0,
                    pcas: Vec::new(),
                    sparse_dim: descriptor.len(),
                    scaling: Vec::new(),
                    parts: Vec::new(),
                    weights: Vec::new(),
                },
                None,
            ));
        }
        let rows: Vec<&[f32]> = descriptions
            .iter()
            .map(|d| match d.dense() {
                Some(v) if v.len() == blocks * block_len => Ok(v),
                _ => Err(Error::InvalidData(
                    "descriptions were computed with other settings".into(),
                )),
            })
            .collect::<Result<_>>()?;
        let pcas = match spec.block_pca {
            None => Vec::new(),
            Some(k) => (0..blocks)
                .into_par_iter()
                .map(|b| {
                    let mut data: Vec<f32> = rows
                        .iter()
                        .flat_map(|r| r[b * block_len..(b + 1) * block_len].iter().copied())
                        .collect();
                    data.chunks_exact_mut(block_len)
                        .for_each(|block| prepare_input(spec, block));
                    Pca::fit(Components::Count(k.min(block_len)), &data, block_len)
                })
                .collect::<Result<_>>()?,
        };
        let mut fm = FeatureMap {
            spec: spec.clone(),
            blocks,
            block_len,
            pcas,
            sparse_dim: 0,
            scaling: Vec::new(),
            parts: Vec::new(),
            weights: Vec::new(),
        };
        let mut scaled = None;
        if spec.scale {
            let rows: Vec<Vec<f32>> = descriptions
                .par_iter()
                .map(|d| fm.dense(d))
                .collect::<Result<_>>()?;
            fm.scaling = (0..fm.dim())
                .map(|j| {
                    let (lo, hi) = rows
                        .iter()
                        .fold((f32::INFINITY, f32::NEG_INFINITY), |(l, h), r| {
                            (l.min(r[j]), h.max(r[j]))
                        });
                    let mid = (lo + hi) / 2.0;
                    let factor = if hi > lo { 2.0 / (hi - lo) } else { 0.0 };
                    (mid, factor)
                })
                .collect();
            let mut rows = rows.concat();
            rows.chunks_exact_mut(fm.dim())
                .for_each(|row| fm.apply_scaling(row));
            scaled = Some(rows);
        }
        Ok((fm, scaled))
    }

    /// x' = (x - offset) * factor per dimension (nothing without scaling).
    fn apply_scaling(&self, row: &mut [f32]) {
        for (v, &(offset, factor)) in row.iter_mut().zip(&self.scaling) {
            *v = (*v - offset) * factor;
        }
    }

    /// Checks a map read from a file against the model's descriptor: the layout
    /// [`FeatureMap::fit`] gives that descriptor (a combination's parts and weights, a CRFH's
    /// sparse dimension, a dense descriptor's blocks), valid projections of the block length,
    /// one finite scaling per feature.
    pub fn validate(&self, descriptor: &Descriptor) -> Result<()> {
        let bad = |what: &str| {
            Err(Error::InvalidData(format!(
                "the feature map does not match the descriptor ({what})"
            )))
        };
        if let Descriptor::Combination(parts) = descriptor {
            if self.parts.len() != parts.len() || self.weights.len() != parts.len() {
                return bad("parts");
            }
            if self.weights.iter().any(|w| !w.is_finite()) {
                return bad("part weights");
            }
            if self.blocks != 0 || self.sparse_dim != 0 || !self.pcas.is_empty() {
                return bad("a combination's own blocks");
            }
            for (map, part) in self.parts.iter().zip(parts) {
                map.validate(part)?;
            }
            return Ok(());
        }
        if !self.parts.is_empty() || !self.weights.is_empty() {
            return bad("parts of a single descriptor");
        }
        if self.spec.power.is_some_and(|p| !(p.is_finite() && p > 0.0)) {
            return bad("power");
        }
        if let Descriptor::Crfh(_) = descriptor {
            if self.sparse_dim != descriptor.len()
                || !self.pcas.is_empty()
                || !self.scaling.is_empty()
            {
                return bad("CRFH histogram");
            }
            return Ok(());
        }
        if self.sparse_dim != 0 || (self.blocks, self.block_len) != descriptor.blocks() {
            return bad("blocks");
        }
        if !self.pcas.is_empty() {
            if self.pcas.len() != self.blocks {
                return bad("one PCA per block");
            }
            for p in &self.pcas {
                p.validate()?;
                if p.dim() != self.block_len {
                    return bad("PCA input");
                }
            }
        }
        if !self.scaling.is_empty()
            && (self.scaling.len() != self.dim()
                || self
                    .scaling
                    .iter()
                    .any(|(o, f)| !(o.is_finite() && f.is_finite())))
        {
            return bad("scaling");
        }
        Ok(())
    }

    /// The settings.
    pub fn spec(&self) -> &FeatureSpec {
        &self.spec
    }

    /// True for sparse feature vectors.
    pub fn is_sparse(&self) -> bool {
        self.sparse_dim > 0 || self.parts.iter().any(FeatureMap::is_sparse)
    }

    /// A combination's parts, with their coordinate ranges [start, end) in the feature vector
    /// (empty for a single descriptor).
    pub fn part_ranges(&self) -> Vec<(usize, usize)> {
        let mut at = 0;
        self.parts
            .iter()
            .map(|p| {
                at += p.dim();
                (at - p.dim(), at)
            })
            .collect()
    }

    /// The length of a feature vector.
    pub fn dim(&self) -> usize {
        if !self.parts.is_empty() {
            self.parts.iter().map(FeatureMap::dim).sum()
        } else if self.sparse_dim > 0 {
            self.sparse_dim
        } else if self.pcas.is_empty() {
            self.blocks * self.block_len
        } else {
            self.pcas.iter().map(Pca::k).sum()
        }
    }

    /// The length of the description it expects (dense) or its dimension (sparse).
    pub fn input_len(&self) -> usize {
        if !self.parts.is_empty() {
            self.parts.iter().map(FeatureMap::input_len).sum()
        } else if self.sparse_dim > 0 {
            self.sparse_dim
        } else {
            self.blocks * self.block_len
        }
    }

    /// The projections, one per block (empty without PCA).
    pub fn pcas(&self) -> &[Pca] {
        &self.pcas
    }

    /// A combination's vector: the parts' vectors, weighted, one after the other.
    fn combined(&self, d: &Description) -> Result<Combined> {
        let parts = match d {
            Description::Parts(p) if p.len() == self.parts.len() => p,
            _ => {
                return Err(Error::InvalidData(
                    "the description does not fit the model's combination".into(),
                ))
            }
        };
        let sparse = self.is_sparse();
        let (mut indices, mut values) = (Vec::new(), Vec::new());
        let mut offset = 0u32;
        for ((map, part), &w) in self.parts.iter().zip(parts).zip(&self.weights) {
            map.with_vector(part, |v| match v {
                VectorRef::Dense(v) => {
                    for (i, &x) in v.iter().enumerate() {
                        if !sparse || x != 0.0 {
                            indices.push(offset + i as u32);
                            values.push(x * w);
                        }
                    }
                }
                VectorRef::Sparse {
                    indices: ix,
                    values: vs,
                } => {
                    indices.extend(ix.iter().map(|&i| offset + i));
                    values.extend(vs.iter().map(|&x| x * w));
                }
            })?;
            offset += map.dim() as u32;
        }
        Ok(if sparse {
            Combined::Sparse(indices, values)
        } else {
            Combined::Dense(values)
        })
    }

    /// A dense description's feature vector.
    pub fn dense(&self, d: &Description) -> Result<Vec<f32>> {
        if !self.parts.is_empty() && !self.is_sparse() {
            if let Combined::Dense(v) = self.combined(d)? {
                return Ok(v);
            }
        }
        let v = match d.dense() {
            Some(v) if !self.is_sparse() && v.len() == self.input_len() => v,
            _ => {
                return Err(Error::InvalidData(format!(
                    "the description does not fit the model's features ({} values expected)",
                    self.input_len()
                )))
            }
        };
        let mut out = Vec::with_capacity(self.dim());
        for b in 0..self.blocks {
            let block = &v[b * self.block_len..(b + 1) * self.block_len];
            let start = out.len();
            let prepared: Vec<f32>;
            let block = if prepares_input(&self.spec) {
                prepared = {
                    let mut s = block.to_vec();
                    prepare_input(&self.spec, &mut s);
                    s
                };
                &prepared[..]
            } else {
                block
            };
            match self.pcas.get(b) {
                Some(p) => out.extend(p.transform(block)?),
                None => out.extend_from_slice(block),
            }
            if self.spec.standardise {
                standardise(&mut out[start..]);
            }
        }
        self.apply_scaling(&mut out);
        Ok(out)
    }

    /// Runs `f` on the feature vector of `d` (borrowed when no transform is needed).
    pub fn with_vector<T>(&self, d: &Description, f: impl FnOnce(VectorRef) -> T) -> Result<T> {
        if !self.parts.is_empty() {
            return Ok(match self.combined(d)? {
                Combined::Dense(v) => f(VectorRef::Dense(&v)),
                Combined::Sparse(indices, values) => f(VectorRef::Sparse {
                    indices: &indices,
                    values: &values,
                }),
            });
        }
        match d {
            Description::Sparse(cells) if self.is_sparse() => {
                if cells
                    .last()
                    .is_some_and(|&(i, _)| i as usize >= self.sparse_dim)
                {
                    return Err(Error::InvalidData(
                        "a CRFH cell lies outside the model's histogram".into(),
                    ));
                }
                let (indices, values): (Vec<u32>, Vec<f32>) = cells.iter().copied().unzip();
                Ok(f(VectorRef::Sparse {
                    indices: &indices,
                    values: &values,
                }))
            }
            _ if self.pcas.is_empty()
                && !prepares_input(&self.spec)
                && !self.spec.standardise
                && self.scaling.is_empty()
                && !self.is_sparse() =>
            {
                match d.dense() {
                    Some(v) if v.len() == self.input_len() => Ok(f(VectorRef::Dense(v))),
                    _ => Err(Error::InvalidData(format!(
                        "the description does not fit the model's features ({} values expected)",
                        self.input_len()
                    ))),
                }
            }
            _ => {
                let v = self.dense(d)?;
                Ok(f(VectorRef::Dense(&v)))
            }
        }
    }

    /// The feature vectors of many descriptions, for training.
    pub fn vectors(&self, descriptions: &[Description]) -> Result<Vectors> {
        if !self.parts.is_empty() && self.is_sparse() {
            let rows: Vec<Vec<(u32, f32)>> = descriptions
                .par_iter()
                .map(|d| match self.combined(d)? {
                    Combined::Sparse(i, v) => Ok(i.into_iter().zip(v).collect()),
                    Combined::Dense(_) => {
                        Err(Error::InvalidData("expected a sparse vector".into()))
                    }
                })
                .collect::<Result<_>>()?;
            return Vectors::sparse(self.dim(), rows.iter().map(Vec::as_slice));
        }
        if self.is_sparse() {
            let rows: Vec<&[(u32, f32)]> = descriptions
                .iter()
                .map(|d| match d {
                    Description::Sparse(c) => Ok(c.as_slice()),
                    _ => Err(Error::InvalidData(
                        "expected sparse CRFH descriptions".into(),
                    )),
                })
                .collect::<Result<_>>()?;
            return Vectors::sparse(self.sparse_dim, rows);
        }
        let rows: Vec<Vec<f32>> = descriptions
            .par_iter()
            .map(|d| self.dense(d))
            .collect::<Result<_>>()?;
        Vectors::dense(self.dim(), rows.concat())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use placekit_core::SplitMix64;
    use placekit_vision::pyramid::PyramidParams;

    #[test]
    fn per_block_pca_and_standardisation() {
        let p = PyramidParams::default();
        let desc = Descriptor::PyramidCentrist(p.clone());
        let mut g = SplitMix64::new(1);
        let ds: Vec<Description> = (0..50)
            .map(|_| Description::Global((0..p.len()).map(|_| g.next_f64() as f32).collect()))
            .collect();
        let spec = FeatureSpec {
            block_pca: Some(40),
            standardise: true,
            standardise_input: true,
            scale: false,
            ..FeatureSpec::default()
        };
        let fm = FeatureMap::fit(&spec, &desc, &ds).unwrap();
        assert_eq!(fm.pcas().len(), 31);
        assert_eq!(fm.dim(), 31 * 40);
        let v = fm.dense(&ds[3]).unwrap();
        for b in v.chunks_exact(40) {
            let mean: f32 = b.iter().sum::<f32>() / 40.0;
            let norm: f32 = b.iter().map(|x| x * x).sum::<f32>().sqrt();
            assert!(mean.abs() < 1e-5 && (norm - 1.0).abs() < 1e-4);
        }
        let x = fm.vectors(&ds).unwrap();
        assert_eq!((x.len(), x.dim()), (50, 1240));
        // With scaling, the vectors computed during the fit are the ones computed after it.
        let scaled = FeatureSpec {
            scale: true,
            ..spec.clone()
        };
        let (sm, sx) = FeatureMap::fit_vectors(&scaled, &desc, &ds).unwrap();
        assert_eq!(sx, sm.vectors(&ds).unwrap());
        assert_eq!(sm, FeatureMap::fit(&scaled, &desc, &ds).unwrap());
        assert!(fm.dense(&Description::Global(vec![0.0; 10])).is_err());
        // Without a transform the vector is the description itself.
        let raw = FeatureMap::fit(&FeatureSpec::default(), &desc, &ds).unwrap();
        let same = raw
            .with_vector(&ds[0], |v| v == VectorRef::Dense(ds[0].dense().unwrap()))
            .unwrap();
        assert!(same);
    }

    #[test]
    fn power_normalisation_comes_first_and_keeps_signs() {
        let desc = Descriptor::PyramidCentrist(PyramidParams::default());
        let len = desc.len();
        let mut g = SplitMix64::new(2);
        let ds: Vec<Description> = (0..20)
            .map(|_| Description::Global((0..len).map(|_| g.next_f64() as f32 - 0.25).collect()))
            .collect();
        let root = FeatureSpec {
            power: Some(0.5),
            ..FeatureSpec::default()
        };
        let fm = FeatureMap::fit(&root, &desc, &ds).unwrap();
        let x = ds[1].dense().unwrap();
        let roots: Vec<f32> = x.iter().map(|&v| v.signum() * v.abs().sqrt()).collect();
        assert!(roots.iter().any(|&v| v < 0.0));
        let close = |a: &[f32], b: &[f32]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-6)
        };
        let want = fm.dense(&ds[1]).unwrap();
        assert!(close(&want, &roots));
        fm.with_vector(&ds[1], |v| assert_eq!(v, VectorRef::Dense(&want)))
            .unwrap();
        // Then the rest of the chain reads the mapped values: standardising the mapped
        // blocks equals standardising the square roots by hand.
        let both = FeatureSpec {
            standardise_input: true,
            ..root.clone()
        };
        let fm = FeatureMap::fit(&both, &desc, &ds).unwrap();
        let mut by_hand = roots.clone();
        by_hand.chunks_exact_mut(254).for_each(standardise);
        assert!(close(&fm.dense(&ds[1]).unwrap(), &by_hand));
        for bad in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            let spec = FeatureSpec {
                power: Some(bad),
                ..FeatureSpec::default()
            };
            let e = FeatureMap::fit(&spec, &desc, &ds).unwrap_err().to_string();
            assert!(e.contains("power"), "{e}");
        }
        let crfh = Descriptor::Crfh(placekit_vision::crfh::CrfhParams::parse("Lxx(2,8)").unwrap());
        assert!(FeatureMap::fit(&root, &crfh, &[]).is_err());
        // A combination takes its parts' powers, not one of its own.
        let combination = Descriptor::Combination(vec![desc.clone()]);
        let e = FeatureMap::fit(&root, &combination, &[]).unwrap_err();
        assert!(e.to_string().contains("parts"), "{e}");
    }

    #[test]
    fn validate_accepts_a_fit_and_refuses_a_damaged_or_foreign_map() {
        let p = PyramidParams::default();
        let desc = Descriptor::PyramidCentrist(p.clone());
        let mut g = SplitMix64::new(2);
        let ds: Vec<Description> = (0..30)
            .map(|_| Description::Global((0..p.len()).map(|_| g.next_f64() as f32).collect()))
            .collect();
        let spec = FeatureSpec {
            block_pca: Some(8),
            scale: true,
            ..FeatureSpec::default()
        };
        let fm = FeatureMap::fit(&spec, &desc, &ds).unwrap();
        fm.validate(&desc).unwrap();
        let other =
            Descriptor::GlobalCentrist(placekit_vision::centrist::CentristParams::default());
        assert!(fm.validate(&other).is_err());
        let mut one_pca_short = fm.clone();
        one_pca_short.pcas.pop();
        let mut scaling_short = fm.clone();
        scaling_short.scaling.pop();
        let mut nan_scaling = fm.clone();
        nan_scaling.scaling[0].1 = f32::NAN;
        let mut stray_part = fm.clone();
        stray_part.parts.push(fm.clone());
        for bad in [one_pca_short, scaling_short, nan_scaling, stray_part] {
            assert!(bad.validate(&desc).is_err());
        }
    }
}
