//! Support vector machines, written for placekit (Pronobis et al., IROS 2006, use a χ²-kernel
//! SVM with C = 100; libsvm has no χ² kernel but its precomputed mode, and a dense n x n kernel
//! matrix does not scale).
//!
//! - [`kernel`]: linear, RBF, χ² (`exp(-γ Σ (x-y)² / (x+y))`) and histogram intersection on
//!   dense vectors;
//! - [`smo`]: the C-SVC dual solved by SMO with the second-order working-set selection of
//!   Fan, Chen & Lin (JMLR 2005), as libsvm does, with a bounded kernel-row cache;
//! - [`Svm`]: multi-class by one-vs-one voting (libsvm's tie rule: the lowest class index).
//!
//! Not yet here (see the discriminative issue): shrinking, sparse vectors, probability
//! outputs (Platt scaling, pairwise coupling), per-class weights, cross-validated grid search,
//! the linear coordinate-descent path, and the comparison with Debian's libsvm-tools.

pub mod kernel;
pub mod smo;

use placekit_core::{ClassSet, Error, Result};
use serde::{Deserialize, Serialize};

pub use kernel::Kernel;
pub use smo::{BinarySvm, SmoParams};

/// A multi-class SVM: one binary machine per pair of classes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Svm {
    classes: usize,
    /// (class a, class b, machine separating a (+1) from b (-1)), a < b, in libsvm's order.
    machines: Vec<(usize, usize, BinarySvm)>,
}

impl Svm {
    /// Trains on `data` (`n` rows of `dim`) with class indices `labels`.
    pub fn fit(
        params: &SmoParams,
        classes: &ClassSet,
        data: &[f32],
        dim: usize,
        labels: &[usize],
    ) -> Result<Svm> {
        let n = labels.len();
        if dim == 0 || data.len() != n * dim {
            return Err(Error::InvalidData(format!(
                "{} values for {n} rows of {dim}",
                data.len()
            )));
        }
        let k = classes.len();
        let mut members: Vec<Vec<usize>> = vec![Vec::new(); k];
        for (i, &l) in labels.iter().enumerate() {
            if l >= k {
                return Err(Error::InvalidData(format!("label {l} outside {k} classes")));
            }
            members[l].push(i);
        }
        if let Some(c) = members.iter().position(|m| m.is_empty()) {
            return Err(Error::InvalidData(format!(
                "class `{}` has no training examples",
                classes.name(c)
            )));
        }
        let mut machines = Vec::new();
        for a in 0..k {
            for b in a + 1..k {
                let idx: Vec<usize> = members[a].iter().chain(&members[b]).copied().collect();
                let x: Vec<f32> = idx
                    .iter()
                    .flat_map(|&i| data[i * dim..(i + 1) * dim].iter().copied())
                    .collect();
                let y: Vec<f64> = idx
                    .iter()
                    .map(|&i| if labels[i] == a { 1.0 } else { -1.0 })
                    .collect();
                machines.push((a, b, BinarySvm::fit(params, &x, dim, &y)?));
            }
        }
        Ok(Svm {
            classes: k,
            machines,
        })
    }

    /// Votes of each class for `x` (one per pairwise machine won).
    pub fn votes(&self, x: &[f32]) -> Vec<usize> {
        let mut v = vec![0usize; self.classes];
        for (a, b, m) in &self.machines {
            if m.decision(x) > 0.0 {
                v[*a] += 1;
            } else {
                v[*b] += 1;
            }
        }
        v
    }

    /// The class with the most votes (the lowest index on ties, as libsvm).
    pub fn predict(&self, x: &[f32]) -> usize {
        let v = self.votes(x);
        let mut best = 0;
        for (c, &n) in v.iter().enumerate() {
            if n > v[best] {
                best = c;
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use placekit_core::SplitMix64;

    #[test]
    fn one_vs_one_separates_three_classes_and_breaks_ties_low() {
        let classes = ClassSet::new(vec!["a".into(), "b".into(), "c".into()]).unwrap();
        let centres = [[0.8f32, 0.1, 0.1], [0.1, 0.8, 0.1], [0.1, 0.1, 0.8]];
        let mut g = SplitMix64::new(4);
        let (mut x, mut l) = (Vec::new(), Vec::new());
        for i in 0..90 {
            let c = i % 3;
            x.extend(
                centres[c]
                    .iter()
                    .map(|&v| (v + (g.next_f64() as f32 - 0.5) * 0.1).max(0.0)),
            );
            l.push(c);
        }
        let svm = Svm::fit(&SmoParams::default(), &classes, &x, 3, &l).unwrap();
        assert_eq!(svm.machines.len(), 3);
        let correct = (0..90)
            .filter(|&i| svm.predict(&x[i * 3..i * 3 + 3]) == l[i])
            .count();
        assert_eq!(correct, 90);
        for (c, centre) in centres.iter().enumerate() {
            assert_eq!(svm.predict(centre), c);
            assert_eq!(svm.votes(centre)[c], 2);
        }
        // A point equidistant from everything can tie 1-1-1: the lowest class wins.
        let v = svm.votes(&[1.0 / 3.0; 3]);
        let best = svm.predict(&[1.0 / 3.0; 3]);
        assert_eq!(v[best], *v.iter().max().unwrap());
        assert!(v[..best].iter().all(|&n| n < v[best]));
        assert!(Svm::fit(&SmoParams::default(), &classes, &x[..6], 3, &[0, 1]).is_err());
    }
}
