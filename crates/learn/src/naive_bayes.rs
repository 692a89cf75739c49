//! Naive Bayes over codeword indices (Wu et al. 2009, Eq. 2-3).
//!
//! A frame is a vector of codeword indices z_1..z_P, one per position (the 16 sub-windows of
//! spatial CENTRIST in the VPC system; one position holding one SOM unit in Temporal
//! Bag-of-Words). Given the class X the positions are independent:
//!
//! P(X | z) ∝ P(X) Π_i P(z_i | X),  with  P(z_i = k | X = c) = (n_cik + α) / (n_c + α K_i),
//!
//! where n_cik counts training frames of class c whose position i holds codeword k and K_i is
//! the size of position i's codebook. α = 1 (Laplace) by default; the prior is uniform by
//! default (the VPC paper's choice, since room frequencies differ between homes) or the
//! empirical class frequencies. Everything is in log space.

use placekit_core::logspace::{arg_max, normalise_log};
use placekit_core::{ClassSet, Error, Result};
use serde::{Deserialize, Serialize};

/// The class prior P(X).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Prior {
    /// Every class equally likely (the default).
    #[default]
    Uniform,
    /// Class frequencies of the training set.
    Empirical,
}

impl std::str::FromStr for Prior {
    type Err = placekit_core::ParseError;

    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        match s {
            "uniform" => Ok(Prior::Uniform),
            "empirical" => Ok(Prior::Empirical),
            _ => Err(placekit_core::ParseError::new(s, "uniform or empirical")),
        }
    }
}

impl std::fmt::Display for Prior {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Prior::Uniform => "uniform",
            Prior::Empirical => "empirical",
        })
    }
}

/// Naive Bayes settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NaiveBayesParams {
    /// Additive smoothing α (> 0). By default, 1 (Laplace).
    pub alpha: f64,
    /// The class prior. By default, uniform.
    pub prior: Prior,
}

impl Default for NaiveBayesParams {
    fn default() -> Self {
        NaiveBayesParams {
            alpha: 1.0,
            prior: Prior::Uniform,
        }
    }
}

/// A trained naive Bayes classifier over codewords.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CodewordNaiveBayes {
    classes: usize,
    /// Codebook size per position.
    codewords: Vec<usize>,
    /// Offset of each position's block within one class's table.
    offsets: Vec<usize>,
    /// Sum of codebook sizes (one class's table length).
    table_len: usize,
    /// ln P(z_i = k | c), class-major: [c][offset_i + k].
    log_prob: Vec<f64>,
    /// ln P(c).
    log_prior: Vec<f64>,
}

impl CodewordNaiveBayes {
    /// Fits the model on `words` (`n` frames x `codewords.len()` positions, row-major) with
    /// class `labels[j]` for frame `j`.
    pub fn fit(
        params: &NaiveBayesParams,
        classes: &ClassSet,
        codewords: &[usize],
        words: &[u32],
        labels: &[usize],
    ) -> Result<Self> {
        if !(params.alpha > 0.0 && params.alpha.is_finite()) {
            return Err(Error::param(
                "alpha",
                format!("{} (smoothing must be a finite number > 0)", params.alpha),
            ));
        }
        let positions = codewords.len();
        if positions == 0 || codewords.contains(&0) {
            return Err(Error::InvalidData(
                "naive Bayes needs at least one position and codeword".into(),
            ));
        }
        if words.len() != labels.len() * positions {
            return Err(Error::InvalidData(format!(
                "{} codewords for {} frames of {positions} positions",
                words.len(),
                labels.len()
            )));
        }
        let n_classes = classes.len();
        let mut offsets = Vec::with_capacity(positions);
        let mut table_len = 0;
        for &k in codewords {
            offsets.push(table_len);
            table_len += k;
        }
        let mut counts = vec![0u64; n_classes * table_len];
        let mut class_count = vec![0u64; n_classes];
        for (frame, &c) in words.chunks_exact(positions).zip(labels) {
            if c >= n_classes {
                return Err(Error::InvalidData(format!(
                    "label index {c} outside {n_classes} classes"
                )));
            }
            class_count[c] += 1;
            for (i, &w) in frame.iter().enumerate() {
                if w as usize >= codewords[i] {
                    return Err(Error::InvalidData(format!(
                        "codeword {w} at position {i} outside a codebook of {}",
                        codewords[i]
                    )));
                }
                counts[c * table_len + offsets[i] + w as usize] += 1;
            }
        }
        if let Some(c) = class_count.iter().position(|&n| n == 0) {
            return Err(Error::InvalidData(format!(
                "class `{}` has no training examples",
                classes.name(c)
            )));
        }
        let alpha = params.alpha;
        let mut log_prob = vec![0f64; n_classes * table_len];
        for (c, &n_c) in class_count.iter().enumerate() {
            for (i, &k) in codewords.iter().enumerate() {
                let denom = (n_c as f64 + alpha * k as f64).ln();
                for w in 0..k {
                    let idx = c * table_len + offsets[i] + w;
                    log_prob[idx] = (counts[idx] as f64 + alpha).ln() - denom;
                }
            }
        }
        let total: u64 = class_count.iter().sum();
        let log_prior = match params.prior {
            Prior::Uniform => vec![-(n_classes as f64).ln(); n_classes],
            Prior::Empirical => class_count
                .iter()
                .map(|&n| (n as f64 / total as f64).ln())
                .collect(),
        };
        Ok(CodewordNaiveBayes {
            classes: n_classes,
            codewords: codewords.to_vec(),
            offsets,
            table_len,
            log_prob,
            log_prior,
        })
    }

    /// Number of classes.
    pub fn classes(&self) -> usize {
        self.classes
    }

    /// Codebook size per position.
    pub fn codewords(&self) -> &[usize] {
        &self.codewords
    }

    /// Checks a classifier read from a file: at least one class, position and codeword; the
    /// offsets and table length those imply; tables of that size with no NaN or +∞.
    pub fn validate(&self) -> Result<()> {
        if self.classes == 0 || self.codewords.is_empty() || self.codewords.contains(&0) {
            return Err(Error::InvalidData(
                "naive Bayes needs at least one class, position and codeword".into(),
            ));
        }
        let mut at = 0usize;
        for (i, (&k, &offset)) in self.codewords.iter().zip(&self.offsets).enumerate() {
            if offset != at {
                return Err(Error::InvalidData(format!(
                    "naive Bayes position {i} starts at {offset}, not {at}"
                )));
            }
            at = at
                .checked_add(k)
                .ok_or_else(|| Error::InvalidData("naive Bayes codebook sizes overflow".into()))?;
        }
        crate::stored::length(
            "the naive Bayes offsets",
            self.offsets.len(),
            self.codewords.len(),
        )?;
        crate::stored::length("one naive Bayes class table", self.table_len, at)?;
        let cells = self.classes.saturating_mul(at);
        crate::stored::length("the naive Bayes tables", self.log_prob.len(), cells)?;
        crate::stored::length("the naive Bayes prior", self.log_prior.len(), self.classes)?;
        let bad = |v: &f64| v.is_nan() || *v == f64::INFINITY;
        if self.log_prob.iter().chain(&self.log_prior).any(bad) {
            return Err(Error::InvalidData(
                "the naive Bayes tables hold NaN or +infinity".into(),
            ));
        }
        Ok(())
    }

    /// ln P(z_i = w | c).
    pub fn log_prob(&self, class: usize, position: usize, word: u32) -> f64 {
        self.log_prob[class * self.table_len + self.offsets[position] + word as usize]
    }

    /// ln P(c), the prior.
    pub fn log_prior(&self) -> &[f64] {
        &self.log_prior
    }

    /// The observation log-likelihood ln P(z | c) = Σ_i ln P(z_i | c) for every class, into `out`.
    pub fn log_likelihood(&self, words: &[u32], out: &mut [f64]) -> Result<()> {
        if words.len() != self.codewords.len() || out.len() != self.classes {
            return Err(Error::InvalidData(format!(
                "naive Bayes expects {} codewords and {} outputs, got {} and {}",
                self.codewords.len(),
                self.classes,
                words.len(),
                out.len()
            )));
        }
        if let Some((i, &w)) = words
            .iter()
            .enumerate()
            .find(|(i, &w)| w as usize >= self.codewords[*i])
        {
            return Err(Error::InvalidData(format!(
                "codeword {w} at position {i} outside a codebook of {}",
                self.codewords[i]
            )));
        }
        for (c, o) in out.iter_mut().enumerate() {
            let table = &self.log_prob[c * self.table_len..(c + 1) * self.table_len];
            *o = words
                .iter()
                .zip(&self.offsets)
                .map(|(&w, &off)| table[off + w as usize])
                .sum();
        }
        Ok(())
    }

    /// The normalised log-posterior ln P(c | z) (prior included).
    pub fn log_posterior(&self, words: &[u32]) -> Result<Vec<f64>> {
        let mut out = vec![0f64; self.classes];
        self.log_likelihood(words, &mut out)?;
        for (o, p) in out.iter_mut().zip(&self.log_prior) {
            *o += p;
        }
        normalise_log(&mut out);
        Ok(out)
    }

    /// The most probable class.
    pub fn predict(&self, words: &[u32]) -> Result<usize> {
        Ok(arg_max(&self.log_posterior(words)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn classes(n: usize) -> ClassSet {
        ClassSet::new((0..n).map(|i| format!("c{i}")).collect()).unwrap()
    }

    #[test]
    fn laplace_estimates_match_hand_computation() {
        // One position, K = 3; class 0 saw words [0, 0, 1], class 1 saw [2].
        let nb = CodewordNaiveBayes::fit(
            &NaiveBayesParams::default(),
            &classes(2),
            &[3],
            &[0, 0, 1, 2],
            &[0, 0, 0, 1],
        )
        .unwrap();
        let p = |c, w| nb.log_prob(c, 0, w).exp();
        assert!((p(0, 0) - 3.0 / 6.0).abs() < 1e-12);
        assert!((p(0, 1) - 2.0 / 6.0).abs() < 1e-12);
        assert!((p(0, 2) - 1.0 / 6.0).abs() < 1e-12);
        assert!((p(1, 2) - 2.0 / 4.0).abs() < 1e-12);
        for c in 0..2 {
            let s: f64 = (0..3).map(|w| p(c, w)).sum();
            assert!((s - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn posterior_is_normalised_and_prior_option_works() {
        let words = [0u32, 1, 0, 1, 1, 0, 1, 1];
        let labels = [0, 0, 0, 1];
        let uni = CodewordNaiveBayes::fit(
            &NaiveBayesParams::default(),
            &classes(2),
            &[2, 2],
            &words,
            &labels,
        )
        .unwrap();
        let post = uni.log_posterior(&[0, 1]).unwrap();
        assert!((post.iter().map(|p| p.exp()).sum::<f64>() - 1.0).abs() < 1e-12);
        assert_eq!(uni.predict(&[0, 1]).unwrap(), 0);
        let emp = CodewordNaiveBayes::fit(
            &NaiveBayesParams {
                prior: Prior::Empirical,
                ..NaiveBayesParams::default()
            },
            &classes(2),
            &[2, 2],
            &words,
            &labels,
        )
        .unwrap();
        assert!((emp.log_prior()[0].exp() - 0.75).abs() < 1e-12);
        // Word (1, 1) was only seen in class 1; with the empirical prior class 0 gains weight.
        let pu = uni.log_posterior(&[1, 1]).unwrap()[1];
        let pe = emp.log_posterior(&[1, 1]).unwrap()[1];
        assert!(pe < pu);
    }

    #[test]
    fn sixteen_positions_do_not_underflow() {
        let positions = vec![50usize; 16];
        let words: Vec<u32> = (0..16 * 200).map(|i| (i % 50) as u32).collect();
        let labels: Vec<usize> = (0..200).map(|i| i % 4).collect();
        let nb = CodewordNaiveBayes::fit(
            &NaiveBayesParams::default(),
            &classes(4),
            &positions,
            &words,
            &labels,
        )
        .unwrap();
        let mut ll = vec![0.0; 4];
        nb.log_likelihood(&[7; 16], &mut ll).unwrap();
        assert!(ll.iter().all(|v| v.is_finite() && *v < 0.0));
    }

    #[test]
    fn empty_class_bad_alpha_and_bad_words_are_errors() {
        let e = CodewordNaiveBayes::fit(
            &NaiveBayesParams::default(),
            &classes(3),
            &[2],
            &[0, 1],
            &[0, 1],
        )
        .unwrap_err();
        assert!(e.to_string().contains("c2"), "{e}");
        let bad = NaiveBayesParams {
            alpha: 0.0,
            ..NaiveBayesParams::default()
        };
        assert!(CodewordNaiveBayes::fit(&bad, &classes(1), &[2], &[0], &[0]).is_err());
        assert!(CodewordNaiveBayes::fit(
            &NaiveBayesParams::default(),
            &classes(1),
            &[2],
            &[5],
            &[0]
        )
        .is_err());
        let nb =
            CodewordNaiveBayes::fit(&NaiveBayesParams::default(), &classes(1), &[2], &[0], &[0])
                .unwrap();
        assert!(nb.predict(&[9]).is_err());
        assert!(nb.predict(&[0, 0]).is_err());
    }

    #[test]
    fn validate_accepts_a_fit_and_refuses_damaged_tables() {
        let nb = CodewordNaiveBayes::fit(
            &NaiveBayesParams::default(),
            &classes(2),
            &[3, 2],
            &[0, 1, 2, 0, 1, 1],
            &[0, 1, 1],
        )
        .unwrap();
        nb.validate().unwrap();
        let mut short = nb.clone();
        short.log_prob.pop();
        let mut offset = nb.clone();
        offset.offsets[1] = 7;
        let mut table_len = nb.clone();
        table_len.table_len = 9;
        let mut prior = nb.clone();
        prior.log_prior.push(0.0);
        let mut nan = nb.clone();
        nan.log_prob[0] = f64::NAN;
        let mut no_classes = nb.clone();
        no_classes.classes = 0;
        for bad in [short, offset, table_len, prior, nan, no_classes] {
            assert!(bad.validate().is_err());
        }
    }
}
