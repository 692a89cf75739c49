//! The keys of a settings document that no setting claimed: a typo in a configuration file
//! (`codebok = "kmeans"`) must be an error, never a silently kept default.
//!
//! [`super::TrainConfig`] is flat as a document but nested as a type (its descriptor and
//! temporal settings are their own structs, flattened), and serde cannot deny unknown fields
//! across a flatten; so the last, flattened field collects what the others left, and reading
//! checks it is empty ([`UnknownKeys::refuse`]).

use serde::de::{Deserializer, IgnoredAny, MapAccess, Visitor};
use serde::ser::{SerializeMap, Serializer};
use serde::{Deserialize, Serialize};

/// The keys no setting claimed, in the document's order. Always empty once read.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct UnknownKeys(pub Vec<String>);

impl UnknownKeys {
    /// An error naming the unknown keys (and, for a TOML `document`, the line of the first;
    /// with the nearest of the `known` keys when one is close), or nothing when every key was
    /// claimed. `known` is asked for only when there is an error to write.
    pub fn refuse(
        &self,
        document: Option<&str>,
        known: impl FnOnce() -> Vec<String>,
    ) -> Result<(), String> {
        let Some(first) = self.0.first() else {
            return Ok(());
        };
        let known = known();
        let line = document.and_then(|text| {
            text.lines().position(|l| {
                let l = l.trim_start().trim_start_matches(['"', '\'']);
                l.strip_prefix(first.as_str()).is_some_and(|rest| {
                    rest.trim_start_matches(['"', '\''])
                        .trim_start()
                        .starts_with('=')
                })
            })
        });
        let keys = self
            .0
            .iter()
            .map(|k| format!("`{k}`"))
            .collect::<Vec<_>>()
            .join(", ");
        let at = line
            .map(|l| format!("line {}: ", l + 1))
            .unwrap_or_default();
        let near = known
            .iter()
            .map(|k| (edit_distance(first, k), k))
            .filter(|&(d, k)| d <= 2.max(k.len() / 4))
            .min()
            .map(|(_, k)| format!(" (did you mean `{k}`?)"))
            .unwrap_or_default();
        Err(format!(
            "{at}unknown key{} {keys}{near}: the keys are the training flags' names without \
             their leading dashes (placekit train --help)",
            if self.0.len() > 1 { "s" } else { "" }
        ))
    }
}

/// Levenshtein's distance between `a` and `b`, in characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let substitute = diagonal + usize::from(ca != cb);
            diagonal = row[j + 1];
            row[j + 1] = substitute.min(row[j] + 1).min(row[j + 1] + 1);
        }
    }
    row[b.len()]
}

impl Serialize for UnknownKeys {
    /// Nothing: flattened into the document, no key.
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_map(Some(0))?.end()
    }
}

impl<'de> Deserialize<'de> for UnknownKeys {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Keys;
        impl<'de> Visitor<'de> for Keys {
            type Value = UnknownKeys;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a map of settings")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<UnknownKeys, A::Error> {
                let mut keys = Vec::new();
                while let Some(key) = map.next_key::<String>()? {
                    map.next_value::<IgnoredAny>()?;
                    keys.push(key);
                }
                Ok(UnknownKeys(keys))
            }
        }
        deserializer.deserialize_map(Keys)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_keys_are_named_with_their_line_and_the_nearest_known_key() {
        let known = ["codebook".to_string(), "k".to_string(), "C".to_string()];
        let known = || known.to_vec();
        assert_eq!(
            UnknownKeys::default().refuse(None, || unreachable!()),
            Ok(())
        );
        let e = UnknownKeys(vec!["codebok".into()])
            .refuse(Some("k = 8\ncodebok = \"kmeans\"\n"), known)
            .unwrap_err();
        assert!(
            e.starts_with("line 2: unknown key `codebok` (did you mean `codebook`?)"),
            "{e}"
        );
        let e = UnknownKeys(vec!["zzzzzz".into(), "y".into()])
            .refuse(None, known)
            .unwrap_err();
        assert!(e.starts_with("unknown keys `zzzzzz`, `y`: "), "{e}");
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
    }
}
