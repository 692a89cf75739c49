//! How the training flags read their values (the `cli` feature): a library choice by its
//! `FromStr`, with its names listed in `--help`.

use clap::builder::{PossibleValuesParser, TypedValueParser};

use crate::spec::DescriptorChoice;

/// A library choice read by its `FromStr`, with its `names` listed in the help.
pub fn named<T>(names: impl IntoIterator<Item = &'static str>) -> impl TypedValueParser<Value = T>
where
    T: std::str::FromStr + Clone + Send + Sync + 'static,
    T::Err: std::error::Error + Send + Sync + 'static,
{
    PossibleValuesParser::new(names).try_map(|s| s.parse::<T>())
}

/// `--descriptor` and `--combine`: the names of [`DescriptorChoice`].
pub fn descriptor_name() -> impl TypedValueParser<Value = DescriptorChoice> {
    named(DescriptorChoice::ALL.map(DescriptorChoice::name))
}
