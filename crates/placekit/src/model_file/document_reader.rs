//! A serde deserializer over a document and its tensors, the inverse of
//! [`super::document_writer`].
//!
//! It reads what the writer writes (objects, variants as a name or a one-key object, tensor
//! references, non-finite floats by name) and refuses, with the path of the offending value:
//! a reference to a missing tensor or to one whose type or length differs from what the
//! reference says, and any field the type being read does not have (a newer file's field
//! must come with a newer format version, which the loader refuses before reading).
//! Tensor elements are handed to the visitor one by one from the file's bytes, so reading
//! allocates nothing beyond the value being built; a field that asks for a tensor newtype
//! (`placekit_core::tensor_field`) of the tensor's element type gets all its bytes at once.

use std::collections::HashMap;
use std::fmt::Display;

use placekit_core::tensor_field;
use safetensors::Dtype;
use serde::de::{self, DeserializeOwned, DeserializeSeed, IntoDeserializer, Visitor};
use serde_json::{Map, Value};

use super::document_writer::{element, ElementValue, DTYPES, TENSOR_KEY};

/// A reading failure, with the path of the value it concerns.
#[derive(Debug)]
pub struct ReadError {
    message: String,
    /// Innermost segment last once complete (segments are added on the way out).
    path: Vec<String>,
}

impl Display for ReadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.path.is_empty() {
            f.write_str(&self.message)
        } else {
            let path: Vec<&str> = self.path.iter().rev().map(String::as_str).collect();
            write!(f, "at {}: {}", path.join("."), self.message)
        }
    }
}

impl std::error::Error for ReadError {}

impl de::Error for ReadError {
    fn custom<T: Display>(msg: T) -> Self {
        ReadError {
            message: msg.to_string(),
            path: Vec::new(),
        }
    }
}

impl ReadError {
    /// The error, one level further out: inside `segment`.
    fn within(mut self, segment: impl ToString) -> ReadError {
        self.path.push(segment.to_string());
        self
    }
}

/// One tensor of the file: its element type, its shape and its little-endian bytes (whose
/// length the safetensors header check matched to the two).
#[derive(Clone, Debug)]
pub struct TensorData<'a> {
    /// Element type.
    pub dtype: Dtype,
    /// Dimensions.
    pub shape: Vec<usize>,
    /// The elements.
    pub bytes: &'a [u8],
}

/// The file's tensors by name.
pub type Tensors<'a> = HashMap<String, TensorData<'a>>;

/// Reads a `T` from `document`, its tensors taken from `tensors`.
pub fn from_document<T: DeserializeOwned>(
    document: &Value,
    tensors: &Tensors<'_>,
) -> Result<T, ReadError> {
    T::deserialize(Reader {
        value: document,
        tensors,
    })
}

/// One document value and the tensors it may refer to.
#[derive(Clone, Copy)]
struct Reader<'v, 't> {
    value: &'v Value,
    tensors: &'t Tensors<'t>,
}

fn error(message: impl Into<String>) -> ReadError {
    ReadError {
        message: message.into(),
        path: Vec::new(),
    }
}

/// The tensor `reference` (a `{"$tensor": ..}` object) names, checked against the reference.
fn referenced<'t>(
    reference: &Map<String, Value>,
    tensors: &'t Tensors<'t>,
) -> Result<(Dtype, &'t [u8], usize), ReadError> {
    let name = reference[TENSOR_KEY]
        .as_str()
        .ok_or_else(|| error("a tensor reference whose name is not a string"))?;
    let view = tensors
        .get(name)
        .ok_or_else(|| error(format!("the file has no tensor `{name}`")))?;
    let dtype = view.dtype;
    if !DTYPES.contains(&dtype) {
        return Err(error(format!(
            "tensor `{name}` has element type {dtype}, which no model field has"
        )));
    }
    let shape = view.shape.as_slice();
    let [len] = shape else {
        return Err(error(format!(
            "tensor `{name}` has shape {shape:?}, not one dimension"
        )));
    };
    let said_dtype = reference.get("dtype").and_then(Value::as_str);
    let said_shape = reference.get("shape").and_then(Value::as_array);
    let said_len = said_shape.and_then(|s| match s.as_slice() {
        [n] => n.as_u64(),
        _ => None,
    });
    if said_dtype != Some(&dtype.to_string()) || said_len != Some(*len as u64) {
        return Err(error(format!(
            "tensor `{name}` is {dtype} x {len}, but the document refers to {} x {}",
            said_dtype.unwrap_or("?"),
            said_len.map_or("?".to_string(), |n| n.to_string())
        )));
    }
    Ok((dtype, view.bytes, *len))
}

impl<'v, 't> Reader<'v, 't> {
    fn at(&self, value: &'v Value) -> Reader<'v, 't> {
        Reader {
            value,
            tensors: self.tensors,
        }
    }

    fn tensor_reference(&self) -> Option<&'v Map<String, Value>> {
        match self.value {
            Value::Object(map) if map.contains_key(TENSOR_KEY) => Some(map),
            _ => None,
        }
    }
}

impl<'de> de::Deserializer<'de> for Reader<'_, '_> {
    type Error = ReadError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, ReadError> {
        match self.value {
            Value::Null => visitor.visit_unit(),
            Value::Bool(b) => visitor.visit_bool(*b),
            Value::Number(n) => {
                if let Some(u) = n.as_u64() {
                    visitor.visit_u64(u)
                } else if let Some(i) = n.as_i64() {
                    visitor.visit_i64(i)
                } else {
                    visitor.visit_f64(n.as_f64().unwrap_or(f64::NAN))
                }
            }
            Value::String(s) => visitor.visit_str(s),
            Value::Array(items) => visitor.visit_seq(Elements {
                tensors: self.tensors,
                items: items.iter().enumerate(),
            }),
            Value::Object(map) => match self.tensor_reference() {
                Some(reference) => {
                    let (dtype, bytes, len) = referenced(reference, self.tensors)?;
                    visitor.visit_seq(TensorElements {
                        dtype,
                        bytes,
                        len,
                        next: 0,
                    })
                }
                None => visitor.visit_map(Fields {
                    reader: self,
                    entries: map.iter(),
                    value: None,
                }),
            },
        }
    }

    fn deserialize_f32<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, ReadError> {
        self.deserialize_f64(visitor)
    }

    fn deserialize_f64<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, ReadError> {
        match self.value.as_str() {
            Some("NaN") => visitor.visit_f64(f64::NAN),
            Some("Infinity") => visitor.visit_f64(f64::INFINITY),
            Some("-Infinity") => visitor.visit_f64(f64::NEG_INFINITY),
            _ => self.deserialize_any(visitor),
        }
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, ReadError> {
        match self.value {
            Value::Null => visitor.visit_none(),
            _ => visitor.visit_some(self),
        }
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        visitor: V,
    ) -> Result<V::Value, ReadError> {
        // A tensor field (`placekit_core::tensor_field`) of the tensor's own element type
        // takes its bytes in one piece; any other is read element by element, as before.
        if let (Some(element), Some(reference)) = (
            name.strip_prefix(tensor_field::NEWTYPE_PREFIX),
            self.tensor_reference(),
        ) {
            let (dtype, bytes, _) = referenced(reference, self.tensors)?;
            if dtype.to_string() == element {
                return visitor.visit_bytes(bytes);
            }
        }
        visitor.visit_newtype_struct(self)
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, ReadError> {
        match self.value {
            Value::String(name) => visitor.visit_enum(Variant {
                name,
                content: None,
                reader: self,
            }),
            Value::Object(map) if map.len() == 1 && self.tensor_reference().is_none() => {
                let (name, content) = map.iter().next().ok_or_else(|| error("empty variant"))?;
                visitor
                    .visit_enum(Variant {
                        name,
                        content: Some(content),
                        reader: self,
                    })
                    .map_err(|e| e.within(name))
            }
            other => Err(error(format!(
                "expected a variant (a name or an object of one key), found {}",
                kind(other)
            ))),
        }
    }

    fn deserialize_ignored_any<V: Visitor<'de>>(self, _visitor: V) -> Result<V::Value, ReadError> {
        Err(error(
            "a field this placekit does not know (the file claims a format version it reads, \
             so it is damaged)",
        ))
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 char str string bytes byte_buf unit
        unit_struct seq tuple tuple_struct map struct identifier
    }
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// The elements of a document array.
struct Elements<'v, 't> {
    tensors: &'t Tensors<'t>,
    items: std::iter::Enumerate<std::slice::Iter<'v, Value>>,
}

impl<'de> de::SeqAccess<'de> for Elements<'_, '_> {
    type Error = ReadError;

    fn next_element_seed<S: DeserializeSeed<'de>>(
        &mut self,
        seed: S,
    ) -> Result<Option<S::Value>, ReadError> {
        match self.items.next() {
            None => Ok(None),
            Some((i, value)) => seed
                .deserialize(Reader {
                    value,
                    tensors: self.tensors,
                })
                .map(Some)
                .map_err(|e| e.within(i)),
        }
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.items.len())
    }
}

/// The elements of a tensor, handed out from its little-endian bytes.
struct TensorElements<'t> {
    dtype: Dtype,
    bytes: &'t [u8],
    len: usize,
    next: usize,
}

impl<'de> de::SeqAccess<'de> for TensorElements<'_> {
    type Error = ReadError;

    fn next_element_seed<S: DeserializeSeed<'de>>(
        &mut self,
        seed: S,
    ) -> Result<Option<S::Value>, ReadError> {
        if self.next == self.len {
            return Ok(None);
        }
        let i = self.next;
        self.next += 1;
        let value = match element(self.dtype, self.bytes, i) {
            ElementValue::U64(v) => seed.deserialize(v.into_deserializer()),
            ElementValue::I64(v) => seed.deserialize(v.into_deserializer()),
            ElementValue::F32(v) => seed.deserialize(v.into_deserializer()),
            ElementValue::F64(v) => seed.deserialize(v.into_deserializer()),
        };
        value.map(Some).map_err(|e: ReadError| e.within(i))
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.len - self.next)
    }
}

/// The fields of a document object.
struct Fields<'v, 't> {
    reader: Reader<'v, 't>,
    entries: serde_json::map::Iter<'v>,
    value: Option<(&'v str, &'v Value)>,
}

impl<'de> de::MapAccess<'de> for Fields<'_, '_> {
    type Error = ReadError;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, ReadError> {
        match self.entries.next() {
            None => Ok(None),
            Some((key, value)) => {
                self.value = Some((key, value));
                let key: de::value::StrDeserializer<'_, ReadError> =
                    key.as_str().into_deserializer();
                seed.deserialize(key).map(Some)
            }
        }
    }

    fn next_value_seed<S: DeserializeSeed<'de>>(&mut self, seed: S) -> Result<S::Value, ReadError> {
        let (key, value) = self
            .value
            .take()
            .ok_or_else(|| error("a map value asked for before its key"))?;
        seed.deserialize(self.reader.at(value))
            .map_err(|e| e.within(key))
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.entries.len())
    }
}

/// A variant: its name and, unless it is a unit variant, its content.
struct Variant<'v, 't> {
    name: &'v str,
    content: Option<&'v Value>,
    reader: Reader<'v, 't>,
}

impl<'de, 'v, 't> de::EnumAccess<'de> for Variant<'v, 't> {
    type Error = ReadError;
    type Variant = Self;

    fn variant_seed<S: DeserializeSeed<'de>>(self, seed: S) -> Result<(S::Value, Self), ReadError> {
        let name: de::value::StrDeserializer<'_, ReadError> = self.name.into_deserializer();
        let v = seed.deserialize(name)?;
        Ok((v, self))
    }
}

impl<'de> de::VariantAccess<'de> for Variant<'_, '_> {
    type Error = ReadError;

    fn unit_variant(self) -> Result<(), ReadError> {
        match self.content {
            None | Some(Value::Null) => Ok(()),
            Some(other) => Err(error(format!(
                "variant {} has no content, found {}",
                self.name,
                kind(other)
            ))),
        }
    }

    fn newtype_variant_seed<S: DeserializeSeed<'de>>(self, seed: S) -> Result<S::Value, ReadError> {
        let content = self.content_or_error()?;
        seed.deserialize(self.reader.at(content))
    }

    fn tuple_variant<V: Visitor<'de>>(
        self,
        _len: usize,
        visitor: V,
    ) -> Result<V::Value, ReadError> {
        let content = self.content_or_error()?;
        de::Deserializer::deserialize_any(self.reader.at(content), visitor)
    }

    fn struct_variant<V: Visitor<'de>>(
        self,
        _fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, ReadError> {
        let content = self.content_or_error()?;
        de::Deserializer::deserialize_any(self.reader.at(content), visitor)
    }
}

impl<'v> Variant<'v, '_> {
    fn content_or_error(&self) -> Result<&'v Value, ReadError> {
        self.content
            .ok_or_else(|| error(format!("variant {} needs content, found none", self.name)))
    }
}

#[cfg(test)]
mod tests {
    use super::super::document_writer::{to_document, Tensor, MIN_TENSOR_LEN};
    use super::*;
    use serde::{Deserialize, Serialize};

    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    enum Shape {
        Unit,
        Newtype(u32),
        Tuple(f32, i16),
        Struct { a: Vec<f64>, b: Option<Box<Shape>> },
    }

    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    struct Everything {
        flag: bool,
        big: u64,
        small: i64,
        scalars: Vec<f64>,
        weights: Vec<f32>,
        indices: Vec<u32>,
        offsets: Vec<usize>,
        signed: Vec<i32>,
        bytes: Vec<u8>,
        pairs: Vec<(u32, f32)>,
        rows: Vec<Vec<f64>>,
        name: String,
        letter: char,
        none: Option<f32>,
        some: Option<Vec<f32>>,
        shapes: Vec<Shape>,
        unit: (),
    }

    fn everything() -> Everything {
        let n = MIN_TENSOR_LEN;
        Everything {
            flag: true,
            big: u64::MAX,
            small: i64::MIN,
            scalars: vec![
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                0.1,
                -0.0,
                1e-310,
            ],
            weights: (0..n * 3).map(|i| (i as f32 * 0.37).sin()).collect(),
            indices: (0..n as u32 * 2).map(|i| i * 7919).collect(),
            offsets: (0..n).map(|i| i << 40).collect(),
            signed: (0..n as i32).map(|i| -i * 3).collect(),
            bytes: (0..=255).collect(),
            pairs: vec![(3, 0.5); n],
            rows: vec![vec![0.25; n], vec![], vec![1.0, 2.0]],
            name: "room \"205\" $tensor".into(),
            letter: 'é',
            none: None,
            some: Some(vec![f32::NAN; n]),
            shapes: vec![
                Shape::Unit,
                Shape::Newtype(9),
                Shape::Tuple(f32::MIN_POSITIVE, -3),
                Shape::Struct {
                    a: (0..n).map(|i| i as f64 / 3.0).collect(),
                    b: Some(Box::new(Shape::Unit)),
                },
            ],
            unit: (),
        }
    }

    /// The document through its JSON text, as a file carries it, and the tensors as views.
    fn round_trip<T: Serialize + DeserializeOwned>(value: &T) -> Result<T, ReadError> {
        let (doc, tensors) = to_document(value).unwrap();
        let text = serde_json::to_string(&doc).unwrap();
        from_text(&text, &tensors)
    }

    fn from_text<T: DeserializeOwned>(
        text: &str,
        tensors: &[(String, Tensor)],
    ) -> Result<T, ReadError> {
        let doc: Value = serde_json::from_str(text).unwrap();
        let views: Tensors<'_> = tensors
            .iter()
            .map(|(n, t)| {
                let data = TensorData {
                    dtype: t.dtype,
                    shape: vec![t.len],
                    bytes: &t.bytes,
                };
                (n.clone(), data)
            })
            .collect();
        from_document(&doc, &views)
    }

    /// Equality that counts two NaNs with the same bits as equal.
    fn same<T: Serialize>(a: &T, b: &T) -> bool {
        postcard::to_stdvec(a).unwrap() == postcard::to_stdvec(b).unwrap()
    }

    #[test]
    fn every_kind_of_value_round_trips_bit_for_bit() {
        let e = everything();
        let back = round_trip(&e).unwrap();
        assert!(same(&back, &e), "{back:?}");
    }

    #[test]
    fn long_arrays_of_one_number_type_become_tensors_of_that_type() {
        let (doc, tensors) = to_document(&everything()).unwrap();
        let kinds: Vec<(&str, String, usize)> = tensors
            .iter()
            .map(|(n, t)| (n.as_str(), t.dtype.to_string(), t.len))
            .collect();
        let n = MIN_TENSOR_LEN;
        assert_eq!(
            kinds,
            [
                ("weights", "F32".to_string(), n * 3),
                ("indices", "U32".into(), n * 2),
                ("offsets", "U64".into(), n),
                ("signed", "I32".into(), n),
                ("bytes", "U8".into(), 256),
                ("rows.0", "F64".into(), n),
                ("some", "F32".into(), n),
                ("shapes.3.Struct.a", "F64".into(), n),
            ]
        );
        assert_eq!(doc["weights"]["$tensor"], "weights");
        assert_eq!(doc["weights"]["dtype"], "F32");
        // Short arrays, mixed tuples and non-finite scalars stay in the document.
        assert_eq!(doc["rows"][2], serde_json::json!([1.0, 2.0]));
        assert_eq!(doc["pairs"][0], serde_json::json!([3, 0.5]));
        assert_eq!(doc["scalars"][0], "NaN");
        assert_eq!(doc["scalars"][2], "-Infinity");
        assert_eq!(doc["big"], u64::MAX);
        assert_eq!(doc["shapes"][0], "Unit");
        assert_eq!(doc["shapes"][1]["Newtype"], 9);
    }

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct Old {
        k: u32,
        centroids: Vec<f32>,
    }

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct New {
        k: u32,
        centroids: Vec<f32>,
        #[serde(default)]
        added: Vec<u32>,
        later: Option<String>,
    }

    #[test]
    fn a_new_field_takes_its_default_and_an_unknown_one_is_refused() {
        let old = Old {
            k: 3,
            centroids: vec![0.5; 100],
        };
        let new: New = {
            let (doc, tensors) = to_document(&old).unwrap();
            from_text(&serde_json::to_string(&doc).unwrap(), &tensors).unwrap()
        };
        assert_eq!(new.centroids, old.centroids);
        assert_eq!((new.added.len(), new.later), (0, None));
        let newer = New {
            k: 3,
            centroids: vec![],
            added: vec![1],
            later: None,
        };
        let (doc, tensors) = to_document(&newer).unwrap();
        let e = from_text::<Old>(&serde_json::to_string(&doc).unwrap(), &tensors).unwrap_err();
        assert!(e.to_string().contains("at added: a field"), "{e}");
    }

    #[test]
    fn damaged_documents_are_errors_that_name_the_value() {
        let e = everything();
        let (doc, tensors) = to_document(&e).unwrap();
        let text = serde_json::to_string(&doc).unwrap();
        let err = |t: &str, ts: &[(String, Tensor)]| {
            from_text::<Everything>(t, ts).unwrap_err().to_string()
        };
        // A tensor missing, of another type, of another length.
        let msg = err(&text, &tensors[1..]);
        assert!(
            msg.contains("at weights: the file has no tensor `weights`"),
            "{msg}"
        );
        let mut retyped = tensors.clone();
        retyped[1].1.dtype = Dtype::I32;
        assert!(err(&text, &retyped).contains("at indices: tensor `indices` is I32"));
        let mut cut = tensors.clone();
        cut[0].1.len -= 1;
        let keep = cut[0].1.bytes.len() - 4;
        cut[0].1.bytes.truncate(keep);
        assert!(err(&text, &cut).contains("the document refers to F32 x 192"));
        // A value of the wrong type, deep inside.
        let bad = text.replace("\"Newtype\":9", "\"Newtype\":-9");
        let msg = err(&bad, &tensors);
        assert!(msg.contains("at shapes.1.Newtype:"), "{msg}");
        let bad = text.replace("\"Unit\"", "\"Triangle\"");
        assert!(err(&bad, &tensors).contains("at shapes.0: unknown variant `Triangle`"));
        let bad = text.replace("\"flag\":true", "\"flag\":\"NaN\"");
        assert!(err(&bad, &tensors).contains("at flag:"));
        // A missing field.
        let bad = text.replace("\"letter\":\"é\",", "");
        assert!(err(&bad, &tensors).contains("missing field `letter`"));
    }

    #[test]
    fn the_reserved_key_cannot_be_written_as_a_field() {
        let mut m = std::collections::BTreeMap::new();
        m.insert(TENSOR_KEY.to_string(), 1u8);
        assert!(to_document(&m).is_err());
        // Map keys must be strings.
        let mut m = std::collections::BTreeMap::new();
        m.insert(1u8, 1u8);
        assert!(to_document(&m).is_err());
    }
}
