//! Evaluation protocols that aggregate over groups.
//!
//! The VPC protocol (Wu et al. 2009, Sec. V): leave one home out — train on all the other
//! homes, test on the held-out one; in each home the accuracy of a category is its correct
//! frames over its frames, the home's accuracy is the mean over its categories, and the
//! system's accuracy is the mean over homes. Category accuracies are also averaged over the
//! homes that have that category (the rows of the paper's Tables II and III).
//!
//! Training and testing are the caller's (they belong to the pipeline, further down the road);
//! this module turns one confusion matrix per group into the protocol's report.

use std::collections::BTreeMap;

use placekit_core::{Error, Result};
use serde::{Deserialize, Serialize};

use crate::metrics::{Confusion, Report};

/// The report of a protocol over groups.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GroupedReport {
    /// Mean over groups of each group's overall accuracy.
    pub overall_accuracy: f64,
    /// Mean over groups of each group's mean class accuracy (the VPC figure).
    pub mean_class_accuracy: f64,
    /// Scored frames over all groups.
    pub frames: u64,
    /// Class order.
    pub classes: Vec<String>,
    /// Class -> accuracy averaged over the groups having that class, and the total count.
    pub per_class: BTreeMap<String, crate::metrics::ClassScore>,
    /// Summed confusion matrix (rows truth, columns prediction).
    pub confusion: Vec<Vec<u64>>,
    /// Each group's own report, by name.
    pub groups: BTreeMap<String, Report>,
}

/// Aggregates one confusion matrix per group.
pub fn aggregate_groups(results: &[(String, Confusion)]) -> Result<GroupedReport> {
    let sum = Confusion::sum(results.iter().map(|(_, c)| c))?
        .ok_or_else(|| Error::InvalidData("no groups to aggregate".into()))?;
    let classes = sum.classes().clone();
    let mean = |v: Vec<f64>| {
        if v.is_empty() {
            None
        } else {
            Some(v.iter().sum::<f64>() / v.len() as f64)
        }
    };
    let per_class = (0..classes.len())
        .map(|c| {
            let accs: Vec<f64> = results
                .iter()
                .filter_map(|(_, m)| m.class_accuracy(c))
                .collect();
            (
                classes.name(c).to_string(),
                crate::metrics::ClassScore {
                    accuracy: mean(accs),
                    count: sum.class_total(c),
                },
            )
        })
        .collect();
    let total = sum.report();
    Ok(GroupedReport {
        overall_accuracy: mean(results.iter().map(|(_, m)| m.overall_accuracy()).collect())
            .unwrap_or(0.0),
        mean_class_accuracy: mean(
            results
                .iter()
                .map(|(_, m)| m.mean_class_accuracy())
                .collect(),
        )
        .unwrap_or(0.0),
        frames: sum.total(),
        classes: total.classes,
        per_class,
        confusion: total.confusion,
        groups: results
            .iter()
            .map(|(n, m)| (n.clone(), m.report()))
            .collect(),
    })
}

impl GroupedReport {
    /// A text table: classes as rows, groups as columns, then the per-group means.
    pub fn table(&self) -> String {
        use std::fmt::Write as _;
        let mut s = String::new();
        let width = self
            .classes
            .iter()
            .map(|c| c.len())
            .max()
            .unwrap_or(5)
            .max(20);
        let col = self
            .groups
            .keys()
            .map(|g| g.len())
            .max()
            .unwrap_or(0)
            .max(9);
        let _ = write!(s, "{:<width$}", "class");
        for g in self.groups.keys() {
            let _ = write!(s, " {g:>col$}");
        }
        let _ = writeln!(s, " {:>9}", "average");
        let pct = |a: Option<f64>| {
            a.map(|a| format!("{:.2}", 100.0 * a))
                .unwrap_or_else(|| "-".into())
        };
        for c in &self.classes {
            let _ = write!(s, "{c:<width$}");
            for r in self.groups.values() {
                let _ = write!(
                    s,
                    " {:>col$}",
                    pct(r.per_class.get(c).and_then(|x| x.accuracy))
                );
            }
            let _ = writeln!(s, " {:>9}", pct(self.per_class[c].accuracy));
        }
        let _ = write!(s, "{:<width$}", "mean class accuracy");
        for r in self.groups.values() {
            let _ = write!(s, " {:>col$}", pct(Some(r.mean_class_accuracy)));
        }
        let _ = writeln!(s, " {:>9}", pct(Some(self.mean_class_accuracy)));
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use placekit_core::ClassSet;

    #[test]
    fn group_means_are_means_of_group_figures() {
        let classes = ClassSet::new(vec!["a".into(), "b".into()]).unwrap();
        let mut g1 = Confusion::new(classes.clone());
        g1.add(0, 0); // a: 1.0
        g1.add(1, 0); // b: 0.0 -> mean 0.5, overall 0.5
        let mut g2 = Confusion::new(classes);
        for _ in 0..3 {
            g2.add(0, 0);
        } // only a: 1.0 -> mean 1.0, overall 1.0
        let r = aggregate_groups(&[("h1".into(), g1), ("h2".into(), g2)]).unwrap();
        assert!((r.mean_class_accuracy - 0.75).abs() < 1e-12);
        assert!((r.overall_accuracy - 0.75).abs() < 1e-12);
        assert_eq!(r.per_class["a"].accuracy, Some(1.0));
        assert_eq!(r.per_class["b"].accuracy, Some(0.0));
        assert_eq!(r.per_class["a"].count, 4);
        assert_eq!(r.frames, 5);
        assert!(aggregate_groups(&[]).is_err());
        assert!(r.table().contains("75.00"));
    }
}
