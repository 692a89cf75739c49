//! An ordered set of class (place category) names.
//!
//! Classifiers work with class indices `0..n`; the [`ClassSet`] maps them to the names that
//! datasets, reports and model files use. The order is fixed at training time and saved with
//! the model, so a confusion matrix always reads in the same order.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Ordered, duplicate-free list of class names. Decoding one (from a model file, say) goes
/// through [`ClassSet::new`]'s checks.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "StoredNames")]
pub struct ClassSet {
    names: Vec<String>,
}

/// [`ClassSet`]'s stored layout, before its checks.
#[derive(Deserialize)]
struct StoredNames {
    names: Vec<String>,
}

impl TryFrom<StoredNames> for ClassSet {
    type Error = Error;

    fn try_from(stored: StoredNames) -> Result<Self> {
        ClassSet::new(stored.names)
    }
}

impl ClassSet {
    /// A class set from names in the given order; fails on duplicates or an empty list.
    pub fn new(names: Vec<String>) -> Result<Self> {
        if names.is_empty() {
            return Err(Error::InvalidData(
                "a class set needs at least one class".into(),
            ));
        }
        for (i, n) in names.iter().enumerate() {
            if n.is_empty() {
                return Err(Error::InvalidData("a class name is empty".into()));
            }
            if names[..i].contains(n) {
                return Err(Error::InvalidData(format!("class `{n}` is listed twice")));
            }
        }
        Ok(ClassSet { names })
    }

    /// Number of classes.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Always false: a class set has at least one class.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// The index of `name`, if it is a class.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// The name of class `index`.
    pub fn name(&self, index: usize) -> &str {
        &self.names[index]
    }

    /// All names, in class order.
    pub fn names(&self) -> &[String] {
        &self.names
    }
}

/// Class-name pairs `FROM=TO` of a flag's values (`--class-map`, `--map`), in order; a value
/// without `=` is a usage error naming `flag`.
pub fn name_pairs(flag: &str, values: &[String]) -> crate::Result<Vec<(String, String)>> {
    values
        .iter()
        .map(|m| {
            m.split_once('=')
                .map(|(a, b)| (a.to_string(), b.to_string()))
                .ok_or_else(|| crate::Error::usage(format!("--{flag} `{m}`: expected FROM=TO")))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lookup_and_validation() {
        let c = ClassSet::new(vec!["kitchen".into(), "bedroom".into()]).unwrap();
        assert_eq!(c.index_of("bedroom"), Some(1));
        assert_eq!(c.index_of("attic"), None);
        assert_eq!(c.name(0), "kitchen");
        assert!(ClassSet::new(vec![]).is_err());
        assert!(ClassSet::new(vec!["a".into(), "a".into()]).is_err());
    }

    #[test]
    fn decoding_checks_like_new() {
        let c = ClassSet::new(vec!["kitchen".into(), "bedroom".into()]).unwrap();
        let bytes = postcard::to_allocvec(&c).unwrap();
        assert_eq!(postcard::from_bytes::<ClassSet>(&bytes).unwrap(), c);
        for names in [vec![], vec!["a", "a"], vec!["a", ""]] {
            let stored = ClassSet {
                names: names.into_iter().map(String::from).collect(),
            };
            let bytes = postcard::to_allocvec(&stored).unwrap();
            assert!(postcard::from_bytes::<ClassSet>(&bytes).is_err());
        }
    }

    #[test]
    fn name_pairs_are_split_at_the_equals_sign() {
        let v = vec!["entrance_hall=corridor".to_string(), "a=b=c".to_string()];
        let p = super::name_pairs("class-map", &v).unwrap();
        assert_eq!(p[0], ("entrance_hall".into(), "corridor".into()));
        assert_eq!(p[1], ("a".into(), "b=c".into()));
        let e = super::name_pairs("class-map", &["x".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("--class-map `x`"), "{e}");
    }
}
