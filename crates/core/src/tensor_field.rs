//! Serde's side of the model file's tensors: a numeric array field that a format-6 reader can
//! hand over as its raw little-endian bytes, in one copy, instead of element by element.
//!
//! A field declared `#[serde(deserialize_with = "placekit_core::tensor_field::deserialize")]`
//! asks its deserializer for a newtype struct named [`TensorElement::NEWTYPE`]
//! (`"$placekit::tensor::F32"` for a `Vec<f32>`). The model file's document reader answers a
//! tensor of that element type with `visit_bytes`; every other deserializer (postcard, JSON)
//! treats a newtype as its content, so the field reads as a plain `Vec<T>` there, byte for
//! byte as before. Nothing changes on the writing side.

use std::marker::PhantomData;

use serde::de::{self, Deserialize, Deserializer, SeqAccess, Visitor};

/// What every tensor newtype's name starts with; the element type's name follows.
pub const NEWTYPE_PREFIX: &str = "$placekit::tensor::";

/// An element type a tensor field may hold.
pub trait TensorElement: Sized + for<'de> Deserialize<'de> {
    /// The newtype name the field asks for: [`NEWTYPE_PREFIX`] and the tensor's element type.
    const NEWTYPE: &'static str;
    /// Bytes per element in the file.
    const SIZE: usize;
    /// The elements of `bytes` (a multiple of `SIZE` long), little-endian; `None` if one does
    /// not fit the type.
    fn from_le(bytes: &[u8]) -> Option<Vec<Self>>;
}

/// The `N`-byte little-endian words of `bytes`, converted by `f` (a loop the compiler turns
/// into wide loads and stores).
fn words<const N: usize, T>(bytes: &[u8], f: impl Fn([u8; N]) -> T) -> Vec<T> {
    bytes
        .chunks_exact(N)
        .map(|b| {
            let mut w = [0u8; N];
            w.copy_from_slice(b);
            f(w)
        })
        .collect()
}

macro_rules! element {
    ($t:ty, $name:literal) => {
        impl TensorElement for $t {
            const NEWTYPE: &'static str = concat!("$placekit::tensor::", $name);
            const SIZE: usize = std::mem::size_of::<$t>();
            fn from_le(bytes: &[u8]) -> Option<Vec<Self>> {
                Some(words(bytes, <$t>::from_le_bytes))
            }
        }
    };
}

element!(f32, "F32");
element!(f64, "F64");
element!(u32, "U32");

impl TensorElement for usize {
    const NEWTYPE: &'static str = "$placekit::tensor::U64";
    const SIZE: usize = 8;
    fn from_le(bytes: &[u8]) -> Option<Vec<Self>> {
        let wide = words(bytes, u64::from_le_bytes);
        wide.iter()
            .all(|&v| usize::try_from(v).is_ok())
            .then(|| wide.into_iter().map(|v| v as usize).collect())
    }
}

/// Reads a `Vec<T>` field, from a tensor's bytes where the deserializer offers them.
pub fn deserialize<'de, D: Deserializer<'de>, T: TensorElement>(d: D) -> Result<Vec<T>, D::Error> {
    d.deserialize_newtype_struct(T::NEWTYPE, TensorVisitor(PhantomData))
}

struct TensorVisitor<T>(PhantomData<T>);

impl<'de, T: TensorElement> Visitor<'de> for TensorVisitor<T> {
    type Value = Vec<T>;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a sequence of numbers")
    }

    fn visit_newtype_struct<D: Deserializer<'de>>(self, d: D) -> Result<Vec<T>, D::Error> {
        Vec::<T>::deserialize(d)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<T>, A::Error> {
        let mut out = Vec::new();
        while let Some(v) = seq.next_element()? {
            out.push(v);
        }
        Ok(out)
    }

    fn visit_bytes<E: de::Error>(self, bytes: &[u8]) -> Result<Vec<T>, E> {
        if bytes.len() % T::SIZE != 0 {
            return Err(E::invalid_length(bytes.len(), &self));
        }
        T::from_le(bytes).ok_or_else(|| E::custom("a tensor element out of range"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Serialize;

    #[derive(Debug, PartialEq, Serialize, serde::Deserialize)]
    struct Holder {
        #[serde(deserialize_with = "deserialize")]
        values: Vec<f32>,
        #[serde(deserialize_with = "deserialize")]
        offsets: Vec<usize>,
    }

    #[test]
    fn other_formats_read_the_field_as_a_plain_vector() {
        let h = Holder {
            values: vec![1.5, -0.0, f32::MAX],
            offsets: vec![0, 7, usize::MAX],
        };
        let bytes = postcard::to_allocvec(&h).unwrap();
        #[derive(Serialize)]
        struct Plain<'a> {
            values: &'a [f32],
            offsets: &'a [usize],
        }
        let plain = Plain {
            values: &h.values,
            offsets: &h.offsets,
        };
        assert_eq!(bytes, postcard::to_allocvec(&plain).unwrap());
        assert_eq!(postcard::from_bytes::<Holder>(&bytes).unwrap(), h);
        let json = serde_json::to_string(&h).unwrap();
        assert_eq!(serde_json::from_str::<Holder>(&json).unwrap(), h);
    }

    #[test]
    fn bytes_read_little_endian_and_refuse_a_ragged_length() {
        let v: Result<Vec<f32>, de::value::Error> =
            TensorVisitor(PhantomData).visit_bytes(&[0, 0, 0xc0, 0x3f, 0, 0, 0x80, 0xbf]);
        assert_eq!(v.unwrap(), vec![1.5, -1.0]);
        let v: Result<Vec<f32>, de::value::Error> = TensorVisitor(PhantomData).visit_bytes(&[0; 5]);
        assert!(v.is_err());
    }
}
