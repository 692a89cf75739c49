//! The parameter language: the short strings that name a codebook (`som:15x15`), a classifier
//! (`svm:chi2`), a temporal integrator (`window:50`) and the other choices of a training run.
//!
//! The CLI's flags, a configuration file and the Python package all speak it. Each choice is a
//! type whose [`FromStr`] accepts the canonical spelling and a few aliases (`hik` for
//! `intersection`, `som:15` for `som:15x15`) and whose [`Display`](fmt::Display) writes the
//! canonical one, so that `s.parse::<T>()?.to_string()` is canonical and parsing it again gives
//! the same value. Parsing checks the syntax (and what the syntax alone can tell: a square map,
//! a positive γ, a fraction below 1); ranges that depend on memory or data (a map side of at
//! most [`som::MAX_SIDE`](placekit_learn::som::MAX_SIDE)) are checked by
//! [`TrainParams::check`](crate::TrainParams::check).
//!
//! The CRFH descriptor string (`Lxx(8,28)+Lxy(8,28)`) is
//! [`CrfhParams`](placekit_vision::crfh::CrfhParams)'s own.

use std::fmt;
use std::str::FromStr;

use placekit_learn::adaboost::MultiClass;
use placekit_learn::pca::Components;
use placekit_learn::svm::kernel_map::{KernelMap, MappedKernel};
use placekit_learn::svm::Kernel;
use placekit_temporal::{ChangePointParams, ResetMode};
use serde::{Deserialize, Serialize};

pub use placekit_core::ParseError;

/// The frame descriptor by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DescriptorChoice {
    /// 4x4 sub-window census histograms of the Sobel image (VPC): `spatial-centrist`.
    SpatialCentrist,
    /// One census histogram of the whole image: `global-centrist`.
    GlobalCentrist,
    /// GIST, LEAR's algorithm: `gist`.
    Gist,
    /// Census histograms over a spatial pyramid: `pyramid-centrist`.
    PyramidCentrist,
    /// Composed receptive-field histogram (Pronobis et al. 2006), sparse: `crfh`.
    Crfh,
    /// One SIFT descriptor per sub-window: `spatial-sift`.
    SpatialSift,
    /// Several descriptors together, for an SVM: `combination`.
    Combination,
    /// Laser: Mozos et al.'s geometric features of a scan: `mozos`.
    Mozos,
    /// Laser: the Histogram of Compositions (Uršič et al. 2013): `hoc`.
    Hoc,
}

impl DescriptorChoice {
    /// Every descriptor.
    pub const ALL: [DescriptorChoice; 9] = [
        DescriptorChoice::SpatialCentrist,
        DescriptorChoice::GlobalCentrist,
        DescriptorChoice::Gist,
        DescriptorChoice::PyramidCentrist,
        DescriptorChoice::Crfh,
        DescriptorChoice::SpatialSift,
        DescriptorChoice::Combination,
        DescriptorChoice::Mozos,
        DescriptorChoice::Hoc,
    ];

    /// The name.
    pub fn name(self) -> &'static str {
        match self {
            DescriptorChoice::SpatialCentrist => "spatial-centrist",
            DescriptorChoice::GlobalCentrist => "global-centrist",
            DescriptorChoice::Gist => "gist",
            DescriptorChoice::PyramidCentrist => "pyramid-centrist",
            DescriptorChoice::Crfh => "crfh",
            DescriptorChoice::SpatialSift => "spatial-sift",
            DescriptorChoice::Combination => "combination",
            DescriptorChoice::Mozos => "mozos",
            DescriptorChoice::Hoc => "hoc",
        }
    }
}

impl FromStr for DescriptorChoice {
    type Err = ParseError;

    fn from_str(s: &str) -> Result<Self, ParseError> {
        DescriptorChoice::ALL
            .into_iter()
            .find(|d| d.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = DescriptorChoice::ALL.iter().map(|d| d.name()).collect();
                ParseError::new(s, names.join(", "))
            })
    }
}

impl fmt::Display for DescriptorChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The codebook between descriptor and classifier: `kmeans`, `som:SxS` or `none`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CodebookChoice {
    /// One k-means codebook per sub-window (VPC).
    KMeans,
    /// A square toroidal self-organizing map of `side x side` units (TBoW); `som` alone is
    /// 10x10.
    Som {
        /// Units per side.
        side: usize,
    },
    /// None: the classifier (an SVM, boosting) reads the descriptor itself.
    None,
}

impl CodebookChoice {
    /// The map side of `som` without one.
    pub const DEFAULT_SOM_SIDE: usize = 10;
}

impl FromStr for CodebookChoice {
    type Err = ParseError;

    fn from_str(s: &str) -> Result<Self, ParseError> {
        let expected = "kmeans, none or som:SxS with a square map, e.g. som:15x15";
        Ok(match s {
            "kmeans" => CodebookChoice::KMeans,
            "none" => CodebookChoice::None,
            "som" => CodebookChoice::Som {
                side: Self::DEFAULT_SOM_SIDE,
            },
            _ => {
                let size = s
                    .strip_prefix("som:")
                    .ok_or_else(|| ParseError::new(s, expected))?;
                let (a, b) = size.split_once('x').unwrap_or((size, size));
                match (a.parse::<usize>(), b.parse::<usize>()) {
                    (Ok(a), Ok(b)) if a == b && a > 0 => CodebookChoice::Som { side: a },
                    _ => return Err(ParseError::new(s, expected)),
                }
            }
        })
    }
}

impl fmt::Display for CodebookChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CodebookChoice::KMeans => f.write_str("kmeans"),
            CodebookChoice::Som { side } => write!(f, "som:{side}x{side}"),
            CodebookChoice::None => f.write_str("none"),
        }
    }
}

/// An SVM kernel by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KernelChoice {
    /// exp(-γ χ²(x, y)) (Pronobis et al. 2006): `chi2`, also `chi-square`.
    ChiSquare,
    /// exp(-γ |x - y|²): `rbf`.
    Rbf,
    /// x · y: `linear`.
    Linear,
    /// Σ min(x_i, y_i): `intersection`, also `hik`.
    Intersection,
    /// χ² through Vedaldi & Zisserman's explicit feature map: `chi2-map`.
    ChiSquareMap,
    /// Intersection through the explicit feature map: `intersection-map`, also `hik-map`.
    IntersectionMap,
}

impl KernelChoice {
    /// Every kernel, in the order the help text lists them.
    pub const ALL: [KernelChoice; 6] = [
        KernelChoice::ChiSquare,
        KernelChoice::Rbf,
        KernelChoice::Linear,
        KernelChoice::Intersection,
        KernelChoice::ChiSquareMap,
        KernelChoice::IntersectionMap,
    ];

    /// The canonical name.
    pub fn name(self) -> &'static str {
        match self {
            KernelChoice::ChiSquare => "chi2",
            KernelChoice::Rbf => "rbf",
            KernelChoice::Linear => "linear",
            KernelChoice::Intersection => "intersection",
            KernelChoice::ChiSquareMap => "chi2-map",
            KernelChoice::IntersectionMap => "intersection-map",
        }
    }

    /// The kernel with its γ (χ², RBF) or map order (the `-map` kernels, n in 0..=10).
    pub fn kernel(self, gamma: f64, map_order: u32) -> Kernel {
        match self {
            KernelChoice::ChiSquare => Kernel::ChiSquare { gamma },
            KernelChoice::Rbf => Kernel::Rbf { gamma },
            KernelChoice::Linear => Kernel::Linear,
            KernelChoice::Intersection => Kernel::Intersection,
            KernelChoice::ChiSquareMap => {
                Kernel::Map(KernelMap::new(MappedKernel::ChiSquare, map_order))
            }
            KernelChoice::IntersectionMap => {
                Kernel::Map(KernelMap::new(MappedKernel::Intersection, map_order))
            }
        }
    }

    /// True for the explicit feature maps (a linear SVM on mapped features).
    pub fn is_map(self) -> bool {
        matches!(
            self,
            KernelChoice::ChiSquareMap | KernelChoice::IntersectionMap
        )
    }
}

impl FromStr for KernelChoice {
    type Err = ParseError;

    fn from_str(s: &str) -> Result<Self, ParseError> {
        Ok(match s {
            "chi-square" => KernelChoice::ChiSquare,
            "hik" => KernelChoice::Intersection,
            "hik-map" => KernelChoice::IntersectionMap,
            _ => *KernelChoice::ALL
                .iter()
                .find(|k| k.name() == s)
                .ok_or_else(|| {
                    ParseError::new(
                        s,
                        "chi2, rbf, linear, intersection, chi2-map or intersection-map",
                    )
                })?,
        })
    }
}

impl fmt::Display for KernelChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// How boosting's binary classifiers combine into K classes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoostStructure {
    /// Mozos et al.'s decision list (`boost`, `boost:list`).
    DecisionList,
    /// One classifier per class against the rest (`boost:ovr`).
    OneVsRest,
}

impl BoostStructure {
    /// The structure without a class order (a decision list's order is chosen on validation
    /// data unless one is given).
    pub fn multiclass(self) -> MultiClass {
        match self {
            BoostStructure::DecisionList => MultiClass::DecisionList(None),
            BoostStructure::OneVsRest => MultiClass::OneVsRest,
        }
    }
}

/// The frame classifier: `nb`, `svm:KERNEL` or `boost[:ovr]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClassifierChoice {
    /// Naive Bayes over codewords (`nb`, also `naive-bayes`).
    NaiveBayes,
    /// A one-vs-one SVM with probability outputs (`svm:chi2`; `svm` alone is χ²).
    Svm(KernelChoice),
    /// Boosted decision stumps (Mozos et al. 2005).
    Boost(BoostStructure),
}

impl FromStr for ClassifierChoice {
    type Err = ParseError;

    fn from_str(s: &str) -> Result<Self, ParseError> {
        let expected = "nb, boost, boost:ovr, svm:chi2, svm:rbf, svm:linear, svm:intersection, svm:chi2-map or svm:intersection-map";
        Ok(match s {
            "nb" | "naive-bayes" => ClassifierChoice::NaiveBayes,
            "svm" => ClassifierChoice::Svm(KernelChoice::ChiSquare),
            "boost" | "boost:list" | "boost:decision-list" => {
                ClassifierChoice::Boost(BoostStructure::DecisionList)
            }
            "boost:ovr" | "boost:one-vs-rest" => ClassifierChoice::Boost(BoostStructure::OneVsRest),
            _ => match s.strip_prefix("svm:").map(str::parse) {
                Some(Ok(k)) => ClassifierChoice::Svm(k),
                _ => return Err(ParseError::new(s, expected)),
            },
        })
    }
}

impl fmt::Display for ClassifierChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ClassifierChoice::NaiveBayes => f.write_str("nb"),
            ClassifierChoice::Svm(k) => write!(f, "svm:{k}"),
            ClassifierChoice::Boost(BoostStructure::DecisionList) => f.write_str("boost"),
            ClassifierChoice::Boost(BoostStructure::OneVsRest) => f.write_str("boost:ovr"),
        }
    }
}

/// Temporal integration: `bayes`, `window:L`, `window:inf` or `none`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integration {
    /// The VPC Bayesian filter.
    Bayes,
    /// TBoW's sum of log-likelihoods over the last L frames (`None`: all since the last reset).
    Window(Option<usize>),
    /// Every frame on its own.
    None,
}

impl FromStr for Integration {
    type Err = ParseError;

    fn from_str(s: &str) -> Result<Self, ParseError> {
        let expected = "bayes, window:L (L >= 1 frames), window:inf or none";
        Ok(match s {
            "bayes" => Integration::Bayes,
            "none" => Integration::None,
            "window:inf" | "window:infinity" => Integration::Window(None),
            _ => match s.strip_prefix("window:").map(str::parse::<usize>) {
                Some(Ok(l)) if l > 0 => Integration::Window(Some(l)),
                _ => return Err(ParseError::new(s, expected)),
            },
        })
    }
}

impl fmt::Display for Integration {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Integration::Bayes => f.write_str("bayes"),
            Integration::Window(Some(l)) => write!(f, "window:{l}"),
            Integration::Window(None) => f.write_str("window:inf"),
            Integration::None => f.write_str("none"),
        }
    }
}

/// A window length of the accuracy-vs-L sweep: `L` (frames, at least 1) or `inf`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WindowLength(pub Option<usize>);

impl FromStr for WindowLength {
    type Err = ParseError;

    fn from_str(s: &str) -> Result<Self, ParseError> {
        match s {
            "inf" | "infinity" => Ok(WindowLength(None)),
            n => match n.parse::<usize>() {
                Ok(l) if l > 0 => Ok(WindowLength(Some(l))),
                _ => Err(ParseError::new(s, "a window length: L >= 1 frames, or inf")),
            },
        }
    }
}

impl fmt::Display for WindowLength {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some(l) => write!(f, "{l}"),
            None => f.write_str("inf"),
        }
    }
}

/// When a window restarts: `none`, `oracle` (at true place changes, evaluation only), `auto`
/// (a CUSUM change detector) or `door` (where the laser's geometry shows a doorway passed).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ResetChoice {
    /// Never.
    None,
    /// At the truth's place changes.
    Oracle,
    /// When the CUSUM test calls a change (`auto`, also `automatic`).
    Auto,
    /// Where the robot comes out of a doorway, found in the laser scans' geometry
    /// (`placekit_laser::doorway`; scans only).
    Door,
}

impl ResetChoice {
    /// The window's reset mode, with the CUSUM settings for `auto`.
    pub fn mode(self, cusum: ChangePointParams) -> ResetMode {
        match self {
            ResetChoice::None => ResetMode::None,
            ResetChoice::Oracle => ResetMode::Oracle,
            ResetChoice::Auto => ResetMode::Automatic(cusum),
            // The restarts are the timeline's, cut at the doors (`Sequence::cut_at`).
            ResetChoice::Door => ResetMode::None,
        }
    }
}

impl FromStr for ResetChoice {
    type Err = ParseError;

    fn from_str(s: &str) -> Result<Self, ParseError> {
        Ok(match s {
            "none" => ResetChoice::None,
            "oracle" => ResetChoice::Oracle,
            "auto" | "automatic" => ResetChoice::Auto,
            "door" => ResetChoice::Door,
            _ => return Err(ParseError::new(s, "none, oracle, auto or door")),
        })
    }
}

impl fmt::Display for ResetChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ResetChoice::None => "none",
            ResetChoice::Oracle => "oracle",
            ResetChoice::Auto => "auto",
            ResetChoice::Door => "door",
        })
    }
}

/// The γ of a χ² or RBF kernel: `cv` (chosen by cross-validation) or a positive number.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GammaChoice {
    /// By cross-validation over 2^-4..2^4 / d̄ (d̄ the mean kernel distance).
    CrossValidated,
    /// This value.
    Value(f64),
}

impl FromStr for GammaChoice {
    type Err = ParseError;

    fn from_str(s: &str) -> Result<Self, ParseError> {
        match s {
            "cv" => Ok(GammaChoice::CrossValidated),
            _ => match s.parse::<f64>() {
                Ok(g) if g.is_finite() && g > 0.0 => Ok(GammaChoice::Value(g)),
                _ => Err(ParseError::new(s, "cv or a finite number > 0")),
            },
        }
    }
}

impl fmt::Display for GammaChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GammaChoice::CrossValidated => f.write_str("cv"),
            // Rust prints the shortest string that parses back to the same f64.
            GammaChoice::Value(g) => write!(f, "{g}"),
        }
    }
}

/// The SVM solver: `auto` (coordinate descent for the kernel maps, SMO otherwise), `smo`
/// (any kernel) or `cd` (dual coordinate descent, linear kernels only).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolverChoice {
    /// By kernel.
    Auto,
    /// Sequential minimal optimisation.
    Smo,
    /// Dual coordinate descent.
    Cd,
}

impl FromStr for SolverChoice {
    type Err = ParseError;

    fn from_str(s: &str) -> Result<Self, ParseError> {
        Ok(match s {
            "auto" => SolverChoice::Auto,
            "smo" => SolverChoice::Smo,
            "cd" => SolverChoice::Cd,
            _ => return Err(ParseError::new(s, "auto, smo or cd")),
        })
    }
}

impl fmt::Display for SolverChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            SolverChoice::Auto => "auto",
            SolverChoice::Smo => "smo",
            SolverChoice::Cd => "cd",
        })
    }
}

/// Principal components kept before a SOM: a count (`80`), a variance fraction strictly
/// between 0 and 1 (`0.95`) or `none`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PcaChoice(pub Option<Components>);

impl FromStr for PcaChoice {
    type Err = ParseError;

    fn from_str(s: &str) -> Result<Self, ParseError> {
        let expected = "a number of components (>= 1), a variance fraction in (0, 1) or none";
        if s == "none" {
            return Ok(PcaChoice(None));
        }
        if let Ok(k) = s.parse::<usize>() {
            return match k {
                0 => Err(ParseError::new(s, expected)),
                k => Ok(PcaChoice(Some(Components::Count(k)))),
            };
        }
        match s.parse::<f64>() {
            Ok(f) if f > 0.0 && f < 1.0 => Ok(PcaChoice(Some(Components::VarianceFraction(f)))),
            _ => Err(ParseError::new(s, expected)),
        }
    }
}

impl fmt::Display for PcaChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            None => f.write_str("none"),
            Some(Components::Count(k)) => write!(f, "{k}"),
            Some(Components::VarianceFraction(x)) => write!(f, "{x}"),
        }
    }
}

/// A positive count or `none` (a GIST input size, principal components per block).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CountOrNone(pub Option<usize>);

impl FromStr for CountOrNone {
    type Err = ParseError;

    fn from_str(s: &str) -> Result<Self, ParseError> {
        match s {
            "none" => Ok(CountOrNone(None)),
            _ => match s.parse::<usize>() {
                Ok(n) if n > 0 => Ok(CountOrNone(Some(n))),
                _ => Err(ParseError::new(s, "a number >= 1 or none")),
            },
        }
    }
}

impl fmt::Display for CountOrNone {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            None => f.write_str("none"),
            Some(n) => write!(f, "{n}"),
        }
    }
}

/// Serde for the choices: each is stored as its canonical string (a configuration file says
/// `codebook = "som:15x15"`), and read through its [`FromStr`].
macro_rules! serde_as_string {
    ($($t:ty),* $(,)?) => {$(
        impl serde::Serialize for $t {
            fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                serializer.collect_str(self)
            }
        }

        impl<'de> serde::Deserialize<'de> for $t {
            fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                as_string::deserialize(deserializer)
            }
        }
    )*};
}

serde_as_string!(
    DescriptorChoice,
    CodebookChoice,
    KernelChoice,
    ClassifierChoice,
    Integration,
    ResetChoice,
    GammaChoice,
    SolverChoice,
    PcaChoice,
    CountOrNone,
);

/// `#[serde(with = "placekit::spec::as_string")]`: a field stored as its [`Display`](fmt::Display)
/// string and read through its [`FromStr`] (for the other crates' choices: the SOM's
/// training rule and initialisation, the naive Bayes prior).
pub mod as_string {
    use super::*;

    /// Writes `value` as its string.
    pub fn serialize<T: fmt::Display, S: serde::Serializer>(
        value: &T,
        serializer: S,
    ) -> Result<S::Ok, S::Error> {
        serializer.collect_str(value)
    }

    /// Reads a string and parses it; a bad one is the parser's message.
    pub fn deserialize<'de, T, D>(deserializer: D) -> Result<T, D::Error>
    where
        T: FromStr,
        T::Err: fmt::Display,
        D: serde::Deserializer<'de>,
    {
        let s = <String as serde::Deserialize>::deserialize(deserializer)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

/// Parses `s` as a `T` and, if it parses, checks the round trip: its canonical spelling parses
/// back to the same value and is its own canonical spelling. `Ok(Some(canonical))`,
/// `Ok(None)` if `s` is not a `T`, `Err` saying how the round trip fails (the fuzzer's and the
/// tests' property).
pub fn round_trip<T>(s: &str) -> Result<Option<String>, String>
where
    T: FromStr + fmt::Display + PartialEq + fmt::Debug,
    T::Err: fmt::Display,
{
    let Ok(value) = s.parse::<T>() else {
        return Ok(None);
    };
    let canonical = value.to_string();
    let again = canonical
        .parse::<T>()
        .map_err(|e| format!("`{canonical}` (from `{s}`) does not parse: {e}"))?;
    if again != value {
        return Err(format!(
            "`{s}` -> {value:?} -> `{canonical}` -> {again:?}: the value changes"
        ));
    }
    if again.to_string() != canonical {
        return Err(format!("`{canonical}` is not its own canonical spelling"));
    }
    Ok(Some(canonical))
}

/// [`round_trip`] of `s` as every choice of this module.
pub fn round_trip_all(s: &str) -> Result<(), String> {
    round_trip::<DescriptorChoice>(s)?;
    round_trip::<CodebookChoice>(s)?;
    round_trip::<KernelChoice>(s)?;
    round_trip::<ClassifierChoice>(s)?;
    round_trip::<Integration>(s)?;
    round_trip::<ResetChoice>(s)?;
    round_trip::<GammaChoice>(s)?;
    round_trip::<SolverChoice>(s)?;
    round_trip::<PcaChoice>(s)?;
    round_trip::<CountOrNone>(s)?;
    round_trip::<WindowLength>(s)?;
    round_trip::<RoomDecision>(s)?;
    Ok(())
}

/// How a room's category is decided from its scans.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum RoomDecision {
    /// One vector per room (mean and sd of its scans' descriptors), classified once.
    Summary,
    /// Every scan classified; the most frequent category wins.
    MajorityVote,
}

impl std::str::FromStr for RoomDecision {
    type Err = placekit_core::ParseError;

    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        match s {
            "summary" => Ok(RoomDecision::Summary),
            "vote" | "majority" => Ok(RoomDecision::MajorityVote),
            _ => Err(placekit_core::ParseError::new(s, "summary or vote")),
        }
    }
}

impl std::fmt::Display for RoomDecision {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            RoomDecision::Summary => "summary",
            RoomDecision::MajorityVote => "vote",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn canonical<T>(s: &str) -> String
    where
        T: FromStr + fmt::Display + PartialEq + fmt::Debug,
        T::Err: fmt::Display,
    {
        round_trip::<T>(s)
            .unwrap()
            .unwrap_or_else(|| panic!("`{s}` does not parse"))
    }

    #[test]
    fn canonical_spellings_round_trip_and_aliases_become_canonical() {
        for (s, c) in [
            ("kmeans", "kmeans"),
            ("none", "none"),
            ("som", "som:10x10"),
            ("som:15", "som:15x15"),
            ("som:15x15", "som:15x15"),
        ] {
            assert_eq!(canonical::<CodebookChoice>(s), c);
        }
        for (s, c) in [
            ("nb", "nb"),
            ("naive-bayes", "nb"),
            ("svm", "svm:chi2"),
            ("svm:chi-square", "svm:chi2"),
            ("svm:hik", "svm:intersection"),
            ("svm:hik-map", "svm:intersection-map"),
            ("svm:rbf", "svm:rbf"),
            ("boost:list", "boost"),
            ("boost:one-vs-rest", "boost:ovr"),
        ] {
            assert_eq!(canonical::<ClassifierChoice>(s), c);
        }
        for k in KernelChoice::ALL {
            assert_eq!(canonical::<KernelChoice>(k.name()), k.name());
        }
        for (s, c) in [
            ("bayes", "bayes"),
            ("window:50", "window:50"),
            ("window:infinity", "window:inf"),
            ("none", "none"),
        ] {
            assert_eq!(canonical::<Integration>(s), c);
        }
        assert_eq!(canonical::<ResetChoice>("automatic"), "auto");
        assert_eq!(canonical::<GammaChoice>("cv"), "cv");
        assert_eq!(canonical::<GammaChoice>("0.125"), "0.125");
        assert_eq!(canonical::<GammaChoice>("1e-3"), "0.001");
        assert_eq!(canonical::<SolverChoice>("cd"), "cd");
        assert_eq!(canonical::<PcaChoice>("80"), "80");
        assert_eq!(canonical::<PcaChoice>("0.95"), "0.95");
        assert_eq!(canonical::<PcaChoice>("none"), "none");
        assert_eq!(canonical::<CountOrNone>("128"), "128");
    }

    #[test]
    fn malformed_strings_are_errors_that_say_what_was_expected() {
        for s in ["foo", "som:3x4", "som:0", "som:", "som:x", "kmeans:5", ""] {
            let e = s.parse::<CodebookChoice>().unwrap_err();
            assert!(e.to_string().contains("som:SxS"), "{e}");
        }
        for s in ["svm:poly", "svm:", "boost:tree", "bayes"] {
            assert!(s.parse::<ClassifierChoice>().is_err(), "{s}");
        }
        for s in ["window:0", "window:", "window:-3", "window", "kalman"] {
            assert!(s.parse::<Integration>().is_err(), "{s}");
        }
        for s in ["0", "-1", "nan", "inf", "fast"] {
            assert!(s.parse::<GammaChoice>().is_err(), "{s}");
        }
        for s in ["0", "1.0", "1.5", "-0.5", "80.7", "nan"] {
            assert!(s.parse::<PcaChoice>().is_err(), "{s}");
        }
        for s in ["0", "-4", "big"] {
            assert!(s.parse::<CountOrNone>().is_err(), "{s}");
        }
        for s in ["0", "-1", "window:5", "infinite"] {
            assert!(s.parse::<WindowLength>().is_err(), "{s}");
        }
        let e = "window:0".parse::<Integration>().unwrap_err();
        assert_eq!(e.given, "window:0");
        assert!(e.to_string().starts_with("`window:0`: expected"), "{e}");
    }

    #[test]
    fn round_trip_all_holds_for_spellings_of_every_choice() {
        for s in [
            "kmeans",
            "som:7",
            "svm:hik",
            "boost:ovr",
            "window:3",
            "auto",
            "2.5e-2",
            "smo",
            "0.5",
            "none",
            "",
            "som:18446744073709551615",
            "window:18446744073709551616",
            "infinity",
            "50",
            "majority",
            "summary",
        ] {
            round_trip_all(s).unwrap();
        }
    }

    #[test]
    fn every_value_round_trips() {
        let values = [
            CodebookChoice::KMeans,
            CodebookChoice::None,
            CodebookChoice::Som { side: 1 },
            CodebookChoice::Som { side: usize::MAX },
        ];
        for v in values {
            assert_eq!(v.to_string().parse::<CodebookChoice>().unwrap(), v);
        }
        for g in [1e-300, 0.1, 1.0 / 3.0, 7.0, f64::MAX] {
            let v = GammaChoice::Value(g);
            assert_eq!(v.to_string().parse::<GammaChoice>().unwrap(), v);
        }
        for x in [1e-9, 0.1, 0.95, 1.0 - 1e-12] {
            let v = PcaChoice(Some(Components::VarianceFraction(x)));
            assert_eq!(v.to_string().parse::<PcaChoice>().unwrap(), v);
        }
    }
}
