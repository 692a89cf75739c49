//! Reading model files of formats 3 to 5, whose payload is postcard: a struct is its fields
//! in order, with no names and no count, so a field added since cannot take its
//! `#[serde(default)]` there as it does in the named document of format 6 and later.
//!
//! The few structs that gained fields since format 5 keep their derived (de)serialisers as
//! inherent functions (`#[serde(remote = "Self")]`) and implement the traits through
//! [`postcard_layout!`](macro@crate::postcard_layout): while [`within`] runs, they read (and write) their format-5 fields as a
//! tuple and give each later field the value that reproduces the old behaviour; otherwise
//! they read and write as derived.

use std::cell::Cell;

thread_local! {
    static ACTIVE: Cell<bool> = const { Cell::new(false) };
}

/// Whether a format 3-5 postcard payload is being read or written on this thread.
pub fn active() -> bool {
    ACTIVE.with(Cell::get)
}

/// Runs `code` (reading or writing a format 3-5 postcard payload) with the format-5 layouts.
pub fn within<T>(code: impl FnOnce() -> T) -> T {
    struct Reset(bool);
    impl Drop for Reset {
        fn drop(&mut self) {
            ACTIVE.with(|a| a.set(self.0));
        }
    }
    let _reset = Reset(ACTIVE.with(|a| a.replace(true)));
    code()
}

/// `Serialize` and `Deserialize` for a struct declared with `#[serde(remote = "Self")]`
/// whose fields after format 5 are listed with the values that keep format-5 files' meaning:
///
/// ```ignore
/// postcard_layout!(GridSpec { cs: Vec<f64>, gammas: Vec<f64>, relative_gamma: bool,
///     folds: usize } since { fold_scheme: FoldScheme::Shuffled, cv_score: CvScore::Votes });
/// ```
#[macro_export]
macro_rules! postcard_layout {
    ($t:ident { $($old:ident : $ty:ty),+ $(,)? } since { $($new:ident : $val:expr),+ $(,)? }) => {
        impl ::serde::Serialize for $t {
            fn serialize<S: ::serde::Serializer>(&self, s: S) -> ::std::result::Result<S::Ok, S::Error> {
                if $crate::postcard_layout::active() {
                    ::serde::Serialize::serialize(&($(&self.$old,)+), s)
                } else {
                    $t::serialize(self, s)
                }
            }
        }

        impl<'de> ::serde::Deserialize<'de> for $t {
            fn deserialize<D: ::serde::Deserializer<'de>>(d: D) -> ::std::result::Result<Self, D::Error> {
                if $crate::postcard_layout::active() {
                    let ($($old,)+): ($($ty,)+) = ::serde::Deserialize::deserialize(d)?;
                    Ok($t { $($old,)+ $($new: $val,)+ })
                } else {
                    $t::deserialize(d)
                }
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use serde::{Deserialize, Serialize};

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    #[serde(remote = "Self")]
    struct Grown {
        a: u32,
        b: String,
        #[serde(default)]
        c: u8,
    }
    postcard_layout!(Grown { a: u32, b: String } since { c: 7 });

    #[test]
    fn old_layouts_read_only_inside_decode() {
        // The format-5 encoding of the struct before `c`: its two fields in order.
        let old = postcard::to_stdvec(&(3u32, "x".to_string())).unwrap();
        let read = super::within(|| postcard::from_bytes::<Grown>(&old)).unwrap();
        assert_eq!(
            read,
            Grown {
                a: 3,
                b: "x".into(),
                c: 7
            }
        );
        assert!(!super::active());
        // And written so.
        assert_eq!(super::within(|| postcard::to_stdvec(&read)).unwrap(), old);
        // Outside, the derived layout (and a named document's default).
        let new = Grown {
            a: 1,
            b: "y".into(),
            c: 2,
        };
        let bytes = postcard::to_stdvec(&new).unwrap();
        assert_eq!(postcard::from_bytes::<Grown>(&bytes).unwrap(), new);
        let json: Grown = serde_json::from_str(r#"{"a": 1, "b": "z"}"#).unwrap();
        assert_eq!(json.c, 0);
    }
}
