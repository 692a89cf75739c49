//! A depth limit for deserializing recursive types.
//!
//! A combination of descriptors, a room summary of a descriptor and a combination's feature
//! maps nest values of their own type. A serde decoder recurses once per level, so a model file
//! of a few hundred kilobytes that nests a room summary in itself a million times (one byte per
//! level in postcard) overflows the stack and aborts the process before any check can run.
//! Fields of such types deserialize through [`deserialize_nested`], which counts the levels
//! being decoded on this thread and refuses more than [`MAX_NESTING`] with a decoding error
//! (the model loader reports it as a damaged file).

use std::cell::Cell;

use serde::de::Error as _;
use serde::{Deserialize, Deserializer};

/// The deepest nesting of recursive values a decoder accepts. placekit itself writes at most
/// three levels (a combination of room summaries of one descriptor); the limit leaves room
/// for formats to come while keeping the decoder's stack a few kilobytes deep.
pub const MAX_NESTING: usize = 32;

thread_local! {
    static DEPTH: Cell<usize> = const { Cell::new(0) };
}

/// Leaves one level when dropped, also when decoding fails or unwinds.
struct Level;

impl Drop for Level {
    fn drop(&mut self) {
        DEPTH.with(|d| d.set(d.get() - 1));
    }
}

/// Deserializes a field that holds values of the type being decoded (use it as
/// `#[serde(deserialize_with = "placekit_core::nesting::deserialize_nested")]`), refusing to
/// go more than [`MAX_NESTING`] levels deep.
pub fn deserialize_nested<'de, D, T>(deserializer: D) -> Result<T, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    let depth = DEPTH.with(|d| {
        d.set(d.get() + 1);
        d.get()
    });
    let _level = Level;
    if depth > MAX_NESTING {
        return Err(D::Error::custom(format!(
            "values nested more than {MAX_NESTING} levels deep"
        )));
    }
    T::deserialize(deserializer)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Serialize;

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    enum Tree {
        Leaf(u8),
        Node(#[serde(deserialize_with = "deserialize_nested")] Vec<Tree>),
    }

    fn nested(levels: usize) -> Tree {
        (0..levels).fold(Tree::Leaf(7), |t, _| Tree::Node(vec![t]))
    }

    #[test]
    fn nesting_up_to_the_limit_round_trips_and_deeper_is_refused() {
        let ok = nested(MAX_NESTING);
        let bytes = postcard::to_allocvec(&ok).unwrap();
        assert_eq!(postcard::from_bytes::<Tree>(&bytes).unwrap(), ok);
        let deep = postcard::to_allocvec(&nested(MAX_NESTING + 1)).unwrap();
        assert!(postcard::from_bytes::<Tree>(&deep).is_err());
        // A million levels (two bytes each: variant `Node`, one element) is an error, not a
        // stack overflow.
        let hostile: Vec<u8> = [1u8, 1].repeat(1_000_000);
        assert!(postcard::from_bytes::<Tree>(&hostile).is_err());
        // The counter is back at zero after a refusal: a shallow value decodes again.
        assert_eq!(DEPTH.with(Cell::get), 0);
        assert_eq!(postcard::from_bytes::<Tree>(&bytes).unwrap(), ok);
    }
}
