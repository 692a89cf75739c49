//! One file per subcommand; each calls the library and prints, images and scans alike.

mod classify;
mod compare;
mod demo;
mod describe;
mod describe_model;
mod eval;
mod learn_parts;
mod make_tour;
mod map;
mod segment_map;
mod simulate;
mod train;

pub(crate) use classify::classify;
pub(crate) use compare::compare;
pub(crate) use demo::demo;
pub(crate) use describe::describe;
pub(crate) use describe_model::describe_model;
pub(crate) use eval::eval;
pub(crate) use learn_parts::learn_parts;
pub(crate) use make_tour::make_tour;
pub(crate) use map::map;
pub(crate) use segment_map::segment_map;
pub(crate) use simulate::simulate;
pub(crate) use train::train;
