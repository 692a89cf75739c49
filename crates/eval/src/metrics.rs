//! Confusion matrices and the accuracies the papers report.
//!
//! The VPC definition (Wu et al. 2009, Sec. V): the accuracy of a category is the number of
//! correctly categorised frames of that category divided by the number of frames of that
//! category; the mean class accuracy averages the categories that have frames. Overall
//! accuracy is correct frames over all scored frames.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use placekit_core::{ClassSet, Error, Result};
use serde::{Deserialize, Serialize};

/// A confusion matrix: rows are the truth, columns the prediction, in class order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Confusion {
    classes: ClassSet,
    counts: Vec<u64>,
}

impl Confusion {
    /// An empty matrix over `classes`.
    pub fn new(classes: ClassSet) -> Self {
        let n = classes.len();
        Confusion {
            classes,
            counts: vec![0; n * n],
        }
    }

    /// Counts one frame of class `truth` predicted as `predicted`.
    pub fn add(&mut self, truth: usize, predicted: usize) {
        let n = self.classes.len();
        self.counts[truth * n + predicted] += 1;
    }

    /// Adds another matrix over the same classes.
    pub fn merge(&mut self, other: &Confusion) -> Result<()> {
        if other.classes != self.classes {
            return Err(Error::InvalidData(
                "cannot merge confusion matrices over different classes".into(),
            ));
        }
        for (a, b) in self.counts.iter_mut().zip(&other.counts) {
            *a += b;
        }
        Ok(())
    }

    /// The sum of `all` (over the same classes); `None` when there is none.
    pub fn sum<'a>(all: impl IntoIterator<Item = &'a Confusion>) -> Result<Option<Confusion>> {
        let mut all = all.into_iter();
        let Some(first) = all.next() else {
            return Ok(None);
        };
        let mut sum = first.clone();
        for c in all {
            sum.merge(c)?;
        }
        Ok(Some(sum))
    }

    /// The classes.
    pub fn classes(&self) -> &ClassSet {
        &self.classes
    }

    /// Frames of class `truth` predicted as `predicted`.
    pub fn count(&self, truth: usize, predicted: usize) -> u64 {
        self.counts[truth * self.classes.len() + predicted]
    }

    /// Frames of class `truth`.
    pub fn class_total(&self, truth: usize) -> u64 {
        let n = self.classes.len();
        self.counts[truth * n..(truth + 1) * n].iter().sum()
    }

    /// All counted frames.
    pub fn total(&self) -> u64 {
        self.counts.iter().sum()
    }

    /// Accuracy of class `truth`, or `None` if it has no frames.
    pub fn class_accuracy(&self, truth: usize) -> Option<f64> {
        let t = self.class_total(truth);
        (t > 0).then(|| self.count(truth, truth) as f64 / t as f64)
    }

    /// Mean of the class accuracies over classes with frames (0 if none).
    pub fn mean_class_accuracy(&self) -> f64 {
        let accs: Vec<f64> = (0..self.classes.len())
            .filter_map(|c| self.class_accuracy(c))
            .collect();
        if accs.is_empty() {
            0.0
        } else {
            accs.iter().sum::<f64>() / accs.len() as f64
        }
    }

    /// Correct frames over all frames (0 if none).
    pub fn overall_accuracy(&self) -> f64 {
        let t = self.total();
        if t == 0 {
            return 0.0;
        }
        let correct: u64 = (0..self.classes.len()).map(|c| self.count(c, c)).sum();
        correct as f64 / t as f64
    }

    /// The serialisable report.
    pub fn report(&self) -> Report {
        let n = self.classes.len();
        Report {
            overall_accuracy: self.overall_accuracy(),
            mean_class_accuracy: self.mean_class_accuracy(),
            frames: self.total(),
            classes: self.classes.names().to_vec(),
            per_class: (0..n)
                .map(|c| {
                    (
                        self.classes.name(c).to_string(),
                        ClassScore {
                            accuracy: self.class_accuracy(c),
                            count: self.class_total(c),
                        },
                    )
                })
                .collect(),
            confusion: (0..n)
                .map(|t| (0..n).map(|p| self.count(t, p)).collect())
                .collect(),
        }
    }
}

/// Accuracy and frame count of one class.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ClassScore {
    /// Fraction correct (0..1), `null` when the class has no frames.
    pub accuracy: Option<f64>,
    /// Frames of this class.
    pub count: u64,
}

/// The result of one evaluation, as written by `--json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// Correct frames / scored frames (0..1).
    pub overall_accuracy: f64,
    /// Mean of the per-class accuracies (0..1).
    pub mean_class_accuracy: f64,
    /// Scored frames.
    pub frames: u64,
    /// Class order of `confusion`.
    pub classes: Vec<String>,
    /// Class name -> accuracy and count.
    pub per_class: BTreeMap<String, ClassScore>,
    /// Rows = truth, columns = prediction, in `classes` order.
    pub confusion: Vec<Vec<u64>>,
}

impl Report {
    /// A plain-text table: one row per class (accuracy, frames), then the means.
    pub fn table(&self) -> String {
        let width = self
            .classes
            .iter()
            .map(|c| c.len())
            .max()
            .unwrap_or(5)
            .max(20);
        let mut s = String::new();
        let _ = writeln!(s, "{:<width$}  {:>8}  {:>7}", "class", "accuracy", "frames");
        for c in &self.classes {
            let sc = &self.per_class[c];
            let acc = sc
                .accuracy
                .map(|a| format!("{:.2}%", 100.0 * a))
                .unwrap_or_else(|| "-".into());
            let _ = writeln!(s, "{c:<width$}  {acc:>8}  {:>7}", sc.count);
        }
        let _ = writeln!(
            s,
            "{:<width$}  {:>7.2}%  {:>7}",
            "mean class accuracy",
            100.0 * self.mean_class_accuracy,
            ""
        );
        let _ = writeln!(
            s,
            "{:<width$}  {:>7.2}%  {:>7}",
            "overall accuracy",
            100.0 * self.overall_accuracy,
            self.frames
        );
        s
    }

    /// The confusion matrix as text (rows truth, columns prediction).
    pub fn confusion_table(&self) -> String {
        let width = (self.classes.iter().map(|c| c.len()).max().unwrap_or(5) + 2).max(18);
        // Each column as wide as its class name (at least 6), so the header names it.
        let cols: Vec<usize> = self.classes.iter().map(|c| c.len().max(6)).collect();
        let mut s = String::new();
        let _ = write!(s, "{:<width$}", "truth \\ predicted");
        for (c, w) in self.classes.iter().zip(&cols) {
            let _ = write!(s, " {c:>w$}");
        }
        s.push('\n');
        for (c, row) in self.classes.iter().zip(&self.confusion) {
            let _ = write!(s, "{c:<width$}");
            for (v, w) in row.iter().zip(&cols) {
                let _ = write!(s, " {v:>w$}");
            }
            s.push('\n');
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sum_adds_every_matrix_and_refuses_other_classes() {
        let ab = ClassSet::new(vec!["a".into(), "b".into()]).unwrap();
        let (mut x, mut y) = (Confusion::new(ab.clone()), Confusion::new(ab));
        x.add(0, 1);
        y.add(0, 1);
        y.add(1, 1);
        let sum = Confusion::sum([&x, &y]).unwrap().unwrap();
        assert_eq!(sum.overall_accuracy(), 1.0 / 3.0);
        assert!(Confusion::sum(std::iter::empty()).unwrap().is_none());
        let other = Confusion::new(ClassSet::new(vec!["c".into(), "d".into()]).unwrap());
        assert!(Confusion::sum([&x, &other]).is_err());
    }

    #[test]
    fn accuracies_follow_the_vpc_definitions() {
        let classes = ClassSet::new(vec!["a".into(), "b".into(), "c".into()]).unwrap();
        let mut m = Confusion::new(classes);
        for _ in 0..9 {
            m.add(0, 0);
        }
        m.add(0, 1);
        m.add(1, 1);
        m.add(1, 0);
        // class c has no frames: it is left out of the mean.
        assert_eq!(m.class_accuracy(0), Some(0.9));
        assert_eq!(m.class_accuracy(1), Some(0.5));
        assert_eq!(m.class_accuracy(2), None);
        assert!((m.mean_class_accuracy() - 0.7).abs() < 1e-12);
        assert!((m.overall_accuracy() - 10.0 / 12.0).abs() < 1e-12);
        let r = m.report();
        assert_eq!(r.confusion[0], vec![9, 1, 0]);
        assert_eq!(r.per_class["b"].count, 2);
        let json = serde_json::to_value(&r).unwrap();
        assert!(json["per_class"]["c"]["accuracy"].is_null());
        assert!(r.table().contains("90.00%"));
    }
}
