//! Which classes a run uses (`--classes`): all of its data's, or these, in this order.

use placekit_core::Result;
use placekit_eval::dataset::ImageSet;

/// Which classes to use.
#[derive(Debug, Clone, Default)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct ClassChoice {
    /// Use only these classes, in this order (comma-separated).
    #[cfg_attr(feature = "cli", arg(long, value_delimiter = ','))]
    pub classes: Option<Vec<String>>,
}

impl ClassChoice {
    /// The chosen class names (`None`: all).
    pub fn names(&self) -> Option<&[String]> {
        self.classes.as_deref()
    }

    /// `set` with only the chosen classes (all of it without a choice).
    pub fn restrict(&self, set: ImageSet) -> Result<ImageSet> {
        match &self.classes {
            Some(names) => set.restrict(names),
            None => Ok(set),
        }
    }
}
