//! A serde serializer that turns a value into a JSON document and a set of named tensors.
//!
//! The model file of format 6 (see the parent module) keeps a model's parameters and small
//! tables readable and its large arrays as raw little-endian tensors. Serde's data model is
//! mapped as `serde_json` maps it (structs and maps as objects, `None` as `null`, a unit
//! variant as its name, any other variant as an object of one key, the variant's name), with
//! two differences:
//!
//! - every sequence of at least [`MIN_TENSOR_LEN`] numbers of one primitive type (a `Vec<f32>`,
//!   `Vec<u32>`, `Vec<usize>`, ...) becomes a tensor of that type, named by its path in the
//!   document (`quantizer.PerWindow.0.centroids`), and the document holds a reference to it,
//!   `{"$tensor": name, "dtype": "F32", "shape": [n]}`;
//! - a non-finite float is the string `"NaN"`, `"Infinity"` or `"-Infinity"` (JSON has no
//!   number for them).
//!
//! Numbers keep the type they were serialized with (an `f32` stays 32 bits in a tensor, a
//! `usize` is a `U64`), so the reader hands each value back exactly.

use std::fmt::Display;

use safetensors::Dtype;
use serde::ser::{self, Serialize};
use serde_json::{Map, Number, Value};

/// Sequences of at least this many numbers become tensors; shorter ones stay in the document.
pub const MIN_TENSOR_LEN: usize = 64;

/// The key of a tensor reference in the document.
pub const TENSOR_KEY: &str = "$tensor";

/// One array of numbers: its type, its length and its little-endian bytes.
#[derive(Clone, Debug, PartialEq)]
pub struct Tensor {
    /// Element type.
    pub dtype: Dtype,
    /// Number of elements.
    pub len: usize,
    /// `len` elements, little-endian.
    pub bytes: Vec<u8>,
}

impl safetensors::View for &Tensor {
    fn dtype(&self) -> Dtype {
        self.dtype
    }
    fn shape(&self) -> &[usize] {
        std::slice::from_ref(&self.len)
    }
    fn data(&self) -> std::borrow::Cow<'_, [u8]> {
        std::borrow::Cow::Borrowed(&self.bytes)
    }
    fn data_len(&self) -> usize {
        self.bytes.len()
    }
}

/// A serializing failure (a type the document cannot hold).
#[derive(Debug)]
pub struct WriteError(String);

impl Display for WriteError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for WriteError {}

impl ser::Error for WriteError {
    fn custom<T: Display>(msg: T) -> Self {
        WriteError(msg.to_string())
    }
}

/// `value` as a document and its tensors, named by their paths, in the order written.
pub fn to_document<T: Serialize + ?Sized>(
    value: &T,
) -> Result<(Value, Vec<(String, Tensor)>), WriteError> {
    let mut tensors = Vec::new();
    let out = value.serialize(Writer {
        parent: "",
        segment: Segment::Root,
        tensors: &mut tensors,
    })?;
    Ok((out.into_value(), tensors))
}

/// A scalar with the primitive type it was serialized as.
#[derive(Clone, Copy, Debug)]
enum Scalar {
    U8(u8),
    I8(i8),
    U16(u16),
    I16(i16),
    U32(u32),
    I32(i32),
    U64(u64),
    I64(i64),
    F32(f32),
    F64(f64),
}

impl Scalar {
    fn dtype(self) -> Dtype {
        match self {
            Scalar::U8(_) => Dtype::U8,
            Scalar::I8(_) => Dtype::I8,
            Scalar::U16(_) => Dtype::U16,
            Scalar::I16(_) => Dtype::I16,
            Scalar::U32(_) => Dtype::U32,
            Scalar::I32(_) => Dtype::I32,
            Scalar::U64(_) => Dtype::U64,
            Scalar::I64(_) => Dtype::I64,
            Scalar::F32(_) => Dtype::F32,
            Scalar::F64(_) => Dtype::F64,
        }
    }

    fn push_le(self, out: &mut Vec<u8>) {
        match self {
            Scalar::U8(v) => out.push(v),
            Scalar::I8(v) => out.extend_from_slice(&v.to_le_bytes()),
            Scalar::U16(v) => out.extend_from_slice(&v.to_le_bytes()),
            Scalar::I16(v) => out.extend_from_slice(&v.to_le_bytes()),
            Scalar::U32(v) => out.extend_from_slice(&v.to_le_bytes()),
            Scalar::I32(v) => out.extend_from_slice(&v.to_le_bytes()),
            Scalar::U64(v) => out.extend_from_slice(&v.to_le_bytes()),
            Scalar::I64(v) => out.extend_from_slice(&v.to_le_bytes()),
            Scalar::F32(v) => out.extend_from_slice(&v.to_le_bytes()),
            Scalar::F64(v) => out.extend_from_slice(&v.to_le_bytes()),
        }
    }

    /// Element `i` of a little-endian array of `dtype` (one of the types above).
    fn read_le(dtype: Dtype, bytes: &[u8], i: usize) -> Scalar {
        macro_rules! at {
            ($t:ty, $v:ident) => {{
                const N: usize = std::mem::size_of::<$t>();
                let mut b = [0u8; N];
                b.copy_from_slice(&bytes[i * N..(i + 1) * N]);
                Scalar::$v(<$t>::from_le_bytes(b))
            }};
        }
        match dtype {
            Dtype::U8 => Scalar::U8(bytes[i]),
            Dtype::I8 => at!(i8, I8),
            Dtype::U16 => at!(u16, U16),
            Dtype::I16 => at!(i16, I16),
            Dtype::U32 => at!(u32, U32),
            Dtype::I32 => at!(i32, I32),
            Dtype::U64 => at!(u64, U64),
            Dtype::I64 => at!(i64, I64),
            Dtype::F32 => at!(f32, F32),
            _ => at!(f64, F64),
        }
    }

    fn into_value(self) -> Value {
        match self {
            Scalar::U8(v) => Value::from(v),
            Scalar::I8(v) => Value::from(v),
            Scalar::U16(v) => Value::from(v),
            Scalar::I16(v) => Value::from(v),
            Scalar::U32(v) => Value::from(v),
            Scalar::I32(v) => Value::from(v),
            Scalar::U64(v) => Value::from(v),
            Scalar::I64(v) => Value::from(v),
            Scalar::F32(v) => float_value(v as f64),
            Scalar::F64(v) => float_value(v),
        }
    }
}

/// A float as a JSON number, or as the name of a non-finite value.
fn float_value(v: f64) -> Value {
    match Number::from_f64(v) {
        Some(n) => Value::Number(n),
        None if v.is_nan() => Value::from("NaN"),
        None if v > 0.0 => Value::from("Infinity"),
        None => Value::from("-Infinity"),
    }
}

/// What one serialized value became: a scalar (which a sequence may gather into a tensor) or
/// a document value.
enum Out {
    Scalar(Scalar),
    Value(Value),
}

impl Out {
    fn into_value(self) -> Value {
        match self {
            Out::Scalar(s) => s.into_value(),
            Out::Value(v) => v,
        }
    }
}

/// Serializes one value: the one at `segment` of the value at path `parent`. The value's own
/// path is only spelled out when it is a container (whose tensors and errors name it), so
/// that the elements of a long array cost no allocation.
struct Writer<'a> {
    parent: &'a str,
    segment: Segment<'a>,
    tensors: &'a mut Vec<(String, Tensor)>,
}

/// Where a value sits in its parent.
#[derive(Clone, Copy)]
enum Segment<'a> {
    Root,
    Key(&'a str),
    Index(usize),
}

fn child(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

impl<'a> Writer<'a> {
    fn path(&self) -> String {
        match self.segment {
            Segment::Root => self.parent.to_string(),
            Segment::Key(key) => child(self.parent, key),
            Segment::Index(i) => child(self.parent, &i.to_string()),
        }
    }

    fn sequence(self, len: Option<usize>) -> Sequence<'a> {
        Sequence::new(self.path(), self.tensors, len)
    }
}

/// The elements of a sequence so far: numbers of one type (as bytes), or document values.
enum Items {
    Empty,
    Numbers(Dtype, Vec<u8>),
    Values(Vec<Value>),
}

/// A sequence, a tuple or a tuple variant's fields being serialized.
struct Sequence<'a> {
    path: String,
    tensors: &'a mut Vec<(String, Tensor)>,
    items: Items,
    len: usize,
    capacity: usize,
}

impl<'a> Sequence<'a> {
    fn new(path: String, tensors: &'a mut Vec<(String, Tensor)>, len: Option<usize>) -> Self {
        Sequence {
            path,
            tensors,
            items: Items::Empty,
            len: 0,
            capacity: len.unwrap_or(0),
        }
    }

    fn push<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), WriteError> {
        let out = value.serialize(Writer {
            parent: &self.path,
            segment: Segment::Index(self.len),
            tensors: self.tensors,
        })?;
        self.len += 1;
        match (&mut self.items, out) {
            (Items::Empty, Out::Scalar(s)) => {
                let mut bytes =
                    Vec::with_capacity(self.capacity.min(1 << 20) * s.dtype().bitsize() / 8);
                s.push_le(&mut bytes);
                self.items = Items::Numbers(s.dtype(), bytes);
            }
            (Items::Numbers(dtype, bytes), Out::Scalar(s)) if *dtype == s.dtype() => {
                s.push_le(bytes);
            }
            (items, out) => {
                let mut values = match std::mem::replace(items, Items::Empty) {
                    Items::Empty => Vec::new(),
                    Items::Numbers(dtype, bytes) => numbers_to_values(dtype, &bytes),
                    Items::Values(values) => values,
                };
                values.push(out.into_value());
                self.items = Items::Values(values);
            }
        }
        Ok(())
    }

    fn finish(self) -> Value {
        match self.items {
            Items::Empty => Value::Array(Vec::new()),
            Items::Values(values) => Value::Array(values),
            Items::Numbers(dtype, bytes) if self.len < MIN_TENSOR_LEN => {
                Value::Array(numbers_to_values(dtype, &bytes))
            }
            Items::Numbers(dtype, bytes) => {
                let mut reference = Map::new();
                reference.insert(TENSOR_KEY.into(), Value::from(self.path.clone()));
                reference.insert("dtype".into(), Value::from(dtype.to_string()));
                reference.insert("shape".into(), Value::from(vec![self.len]));
                self.tensors.push((
                    self.path,
                    Tensor {
                        dtype,
                        len: self.len,
                        bytes,
                    },
                ));
                Value::Object(reference)
            }
        }
    }
}

fn numbers_to_values(dtype: Dtype, bytes: &[u8]) -> Vec<Value> {
    let n = bytes.len() / (dtype.bitsize() / 8);
    (0..n)
        .map(|i| Scalar::read_le(dtype, bytes, i).into_value())
        .collect()
}

/// An object being serialized (a struct, a map, or a struct variant's fields).
struct Object<'a> {
    path: String,
    tensors: &'a mut Vec<(String, Tensor)>,
    map: Map<String, Value>,
    key: Option<String>,
}

impl<'a> Object<'a> {
    fn new(path: String, tensors: &'a mut Vec<(String, Tensor)>) -> Self {
        Object {
            path,
            tensors,
            map: Map::new(),
            key: None,
        }
    }

    fn field<T: Serialize + ?Sized>(&mut self, key: &str, value: &T) -> Result<(), WriteError> {
        if key == TENSOR_KEY {
            return Err(WriteError(format!(
                "{}: the key {TENSOR_KEY} is reserved for tensor references",
                self.path
            )));
        }
        let writer = Writer {
            parent: &self.path,
            segment: Segment::Key(key),
            tensors: self.tensors,
        };
        let v = value.serialize(writer)?.into_value();
        self.map.insert(key.to_string(), v);
        Ok(())
    }
}

/// `{variant: value}`, the document's form of a variant with content.
fn tagged(variant: &str, value: Value) -> Value {
    let mut map = Map::new();
    map.insert(variant.to_string(), value);
    Value::Object(map)
}

impl<'a> ser::Serializer for Writer<'a> {
    type Ok = Out;
    type Error = WriteError;
    type SerializeSeq = Sequence<'a>;
    type SerializeTuple = Sequence<'a>;
    type SerializeTupleStruct = Sequence<'a>;
    type SerializeTupleVariant = Variant<Sequence<'a>>;
    type SerializeMap = Object<'a>;
    type SerializeStruct = Object<'a>;
    type SerializeStructVariant = Variant<Object<'a>>;

    fn serialize_bool(self, v: bool) -> Result<Out, WriteError> {
        Ok(Out::Value(Value::Bool(v)))
    }
    fn serialize_i8(self, v: i8) -> Result<Out, WriteError> {
        Ok(Out::Scalar(Scalar::I8(v)))
    }
    fn serialize_i16(self, v: i16) -> Result<Out, WriteError> {
        Ok(Out::Scalar(Scalar::I16(v)))
    }
    fn serialize_i32(self, v: i32) -> Result<Out, WriteError> {
        Ok(Out::Scalar(Scalar::I32(v)))
    }
    fn serialize_i64(self, v: i64) -> Result<Out, WriteError> {
        Ok(Out::Scalar(Scalar::I64(v)))
    }
    fn serialize_u8(self, v: u8) -> Result<Out, WriteError> {
        Ok(Out::Scalar(Scalar::U8(v)))
    }
    fn serialize_u16(self, v: u16) -> Result<Out, WriteError> {
        Ok(Out::Scalar(Scalar::U16(v)))
    }
    fn serialize_u32(self, v: u32) -> Result<Out, WriteError> {
        Ok(Out::Scalar(Scalar::U32(v)))
    }
    fn serialize_u64(self, v: u64) -> Result<Out, WriteError> {
        Ok(Out::Scalar(Scalar::U64(v)))
    }
    fn serialize_f32(self, v: f32) -> Result<Out, WriteError> {
        Ok(Out::Scalar(Scalar::F32(v)))
    }
    fn serialize_f64(self, v: f64) -> Result<Out, WriteError> {
        Ok(Out::Scalar(Scalar::F64(v)))
    }
    fn serialize_char(self, v: char) -> Result<Out, WriteError> {
        Ok(Out::Value(Value::String(v.to_string())))
    }
    fn serialize_str(self, v: &str) -> Result<Out, WriteError> {
        Ok(Out::Value(Value::String(v.to_string())))
    }
    fn serialize_bytes(self, v: &[u8]) -> Result<Out, WriteError> {
        let mut seq = self.sequence(Some(v.len()));
        for b in v {
            ser::SerializeSeq::serialize_element(&mut seq, b)?;
        }
        Ok(Out::Value(seq.finish()))
    }
    fn serialize_none(self) -> Result<Out, WriteError> {
        Ok(Out::Value(Value::Null))
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<Out, WriteError> {
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<Out, WriteError> {
        Ok(Out::Value(Value::Null))
    }
    fn serialize_unit_struct(self, _name: &'static str) -> Result<Out, WriteError> {
        Ok(Out::Value(Value::Null))
    }
    fn serialize_unit_variant(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
    ) -> Result<Out, WriteError> {
        Ok(Out::Value(Value::from(variant)))
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _name: &'static str,
        value: &T,
    ) -> Result<Out, WriteError> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        value: &T,
    ) -> Result<Out, WriteError> {
        let path = self.path();
        let writer = Writer {
            parent: &path,
            segment: Segment::Key(variant),
            tensors: self.tensors,
        };
        let v = value.serialize(writer)?.into_value();
        Ok(Out::Value(tagged(variant, v)))
    }
    fn serialize_seq(self, len: Option<usize>) -> Result<Sequence<'a>, WriteError> {
        Ok(self.sequence(len))
    }
    fn serialize_tuple(self, len: usize) -> Result<Sequence<'a>, WriteError> {
        Ok(self.sequence(Some(len)))
    }
    fn serialize_tuple_struct(
        self,
        _name: &'static str,
        len: usize,
    ) -> Result<Sequence<'a>, WriteError> {
        Ok(self.sequence(Some(len)))
    }
    fn serialize_tuple_variant(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        len: usize,
    ) -> Result<Variant<Sequence<'a>>, WriteError> {
        Ok(Variant {
            name: variant,
            inner: Sequence::new(child(&self.path(), variant), self.tensors, Some(len)),
        })
    }
    fn serialize_map(self, _len: Option<usize>) -> Result<Object<'a>, WriteError> {
        Ok(Object::new(self.path(), self.tensors))
    }
    fn serialize_struct(self, _name: &'static str, _len: usize) -> Result<Object<'a>, WriteError> {
        self.serialize_map(None)
    }
    fn serialize_struct_variant(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        _len: usize,
    ) -> Result<Variant<Object<'a>>, WriteError> {
        Ok(Variant {
            name: variant,
            inner: Object::new(child(&self.path(), variant), self.tensors),
        })
    }
}

/// Sequences, tuples and tuple structs are all the same [`Sequence`].
macro_rules! sequence_like {
    ($($trait:ident :: $method:ident),*) => {$(
        impl ser::$trait for Sequence<'_> {
            type Ok = Out;
            type Error = WriteError;
            fn $method<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), WriteError> {
                self.push(value)
            }
            fn end(self) -> Result<Out, WriteError> {
                Ok(Out::Value(self.finish()))
            }
        }
    )*};
}

sequence_like!(
    SerializeSeq::serialize_element,
    SerializeTuple::serialize_element,
    SerializeTupleStruct::serialize_field
);

/// A variant's content being serialized, then wrapped as `{name: content}`.
struct Variant<S> {
    name: &'static str,
    inner: S,
}

impl ser::SerializeTupleVariant for Variant<Sequence<'_>> {
    type Ok = Out;
    type Error = WriteError;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), WriteError> {
        self.inner.push(value)
    }
    fn end(self) -> Result<Out, WriteError> {
        Ok(Out::Value(tagged(self.name, self.inner.finish())))
    }
}

impl ser::SerializeMap for Object<'_> {
    type Ok = Out;
    type Error = WriteError;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), WriteError> {
        let writer = Writer {
            parent: &self.path,
            segment: Segment::Key("key"),
            tensors: self.tensors,
        };
        match key.serialize(writer)?.into_value() {
            Value::String(s) => {
                self.key = Some(s);
                Ok(())
            }
            other => Err(WriteError(format!(
                "{}: map keys must be strings, not {other}",
                self.path
            ))),
        }
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), WriteError> {
        let key = self
            .key
            .take()
            .ok_or_else(|| WriteError("a map value without its key".into()))?;
        self.field(&key, value)
    }
    fn end(self) -> Result<Out, WriteError> {
        Ok(Out::Value(Value::Object(self.map)))
    }
}

impl ser::SerializeStruct for Object<'_> {
    type Ok = Out;
    type Error = WriteError;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), WriteError> {
        self.field(key, value)
    }
    fn end(self) -> Result<Out, WriteError> {
        Ok(Out::Value(Value::Object(self.map)))
    }
}

impl ser::SerializeStructVariant for Variant<Object<'_>> {
    type Ok = Out;
    type Error = WriteError;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), WriteError> {
        self.inner.field(key, value)
    }
    fn end(self) -> Result<Out, WriteError> {
        Ok(Out::Value(tagged(self.name, Value::Object(self.inner.map))))
    }
}

/// Element `i` of a tensor's little-endian bytes, for the reader.
pub(super) fn element(dtype: Dtype, bytes: &[u8], i: usize) -> ElementValue {
    match Scalar::read_le(dtype, bytes, i) {
        Scalar::U8(v) => ElementValue::U64(v as u64),
        Scalar::U16(v) => ElementValue::U64(v as u64),
        Scalar::U32(v) => ElementValue::U64(v as u64),
        Scalar::U64(v) => ElementValue::U64(v),
        Scalar::I8(v) => ElementValue::I64(v as i64),
        Scalar::I16(v) => ElementValue::I64(v as i64),
        Scalar::I32(v) => ElementValue::I64(v as i64),
        Scalar::I64(v) => ElementValue::I64(v),
        Scalar::F32(v) => ElementValue::F32(v),
        Scalar::F64(v) => ElementValue::F64(v),
    }
}

/// A tensor element as the reader hands it to a visitor.
#[derive(Clone, Copy, Debug)]
pub(super) enum ElementValue {
    U64(u64),
    I64(i64),
    F32(f32),
    F64(f64),
}

/// The element types a tensor of the document may have.
pub(super) const DTYPES: [Dtype; 10] = [
    Dtype::U8,
    Dtype::I8,
    Dtype::U16,
    Dtype::I16,
    Dtype::U32,
    Dtype::I32,
    Dtype::U64,
    Dtype::I64,
    Dtype::F32,
    Dtype::F64,
];
