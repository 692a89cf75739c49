//! The `placekit` Python package's native module (`placekit._placekit`), built by maturin
//! (`pip install ./python`): a thin layer over the `placekit` library. Images are numpy
//! `uint8` arrays (H x W grey, or H x W x 3 RGB), read in place; heavy work (training, a
//! folder's evaluation, a frame's descriptor and classification) runs with the GIL released;
//! every library error is raised as `placekit.PlacekitError` carrying the library's message.
//! Training settings are the CLI's flags as keyword arguments (underscores for dashes), so that a model trained here and one trained by `placekit train` with
//! the same settings are the same bytes.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use placekit::config::{ClassChoice, TrainConfig, TrainSettings};
use placekit::eval::dataset::{ImageSet, Sequence};
use placekit::evaluation::{EvalRequest, Protocol};
use placekit::experiment::{train_configured, TrainingFrames};
use placekit::vision::decode::{Decoded, ImageLoader, PixelLayout};
use placekit::{model_file, Describer, Description, FrameOutput, Model, NoProgress, Stream};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

create_exception!(
    _placekit,
    PlacekitError,
    PyException,
    "An error of the placekit library (a damaged file, a bad parameter, ...): its message says which."
);

fn err(e: impl std::fmt::Display) -> PyErr {
    PlacekitError::new_err(e.to_string())
}

/// A training configuration from keyword arguments: the CLI's flags, underscores for dashes
/// (`gist_orientations=[6, 6, 6, 6]`, `codebook="som:15x15"`, `C=100`); an unknown key or a
/// bad value is an error naming it. The values are converted to TOML values and read by the
/// configuration file's own deserializer, so `p_stay=float("nan")` meets the check
/// `--p-stay nan` and `p-stay = nan` meet (issue 29: one validation path); `None` leaves a
/// setting at its default.
fn config(settings: Option<&Bound<'_, PyDict>>) -> PyResult<TrainConfig> {
    let Some(settings) = settings else {
        return Ok(TrainConfig::default());
    };
    let mut table = toml::Table::new();
    for (k, v) in settings.iter() {
        let k: String = k.extract()?;
        if v.is_none() {
            continue;
        }
        let value = toml_value(&v).map_err(|e| err(format!("settings: {k}: {e}")))?;
        table.insert(k.replace('_', "-"), value);
    }
    TrainConfig::from_toml_table(table).map_err(|e| err(format!("settings: {e}")))
}

/// A keyword argument's value as TOML: a bool, an int, a float (NaN and infinities kept), a
/// string, or a list of them.
fn toml_value(v: &Bound<'_, PyAny>) -> Result<toml::Value, String> {
    if v.is_instance_of::<PyBool>() {
        return v
            .extract::<bool>()
            .map(toml::Value::Boolean)
            .map_err(|e| e.to_string());
    }
    if v.is_instance_of::<PyInt>() {
        return v
            .extract::<i64>()
            .map(toml::Value::Integer)
            .map_err(|_| "an integer out of the 64-bit range".to_string());
    }
    if v.is_instance_of::<PyFloat>() {
        return v
            .extract::<f64>()
            .map(toml::Value::Float)
            .map_err(|e| e.to_string());
    }
    if v.is_instance_of::<PyString>() {
        return v
            .extract::<String>()
            .map(toml::Value::String)
            .map_err(|e| e.to_string());
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items = v
            .extract::<Vec<Bound<'_, PyAny>>>()
            .map_err(|e: PyErr| e.to_string())?;
        return items
            .iter()
            .map(toml_value)
            .collect::<Result<Vec<_>, _>>()
            .map(toml::Value::Array);
    }
    let kind = v
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into());
    Err(format!(
        "a value of type {kind}: use a bool, an int, a float, a string or a list of them"
    ))
}

/// A JSON text as Python objects (dicts, lists, numbers).
fn from_json(py: Python<'_>, json: &str) -> PyResult<Py<PyAny>> {
    Ok(py.import("json")?.call_method1("loads", (json,))?.unbind())
}

/// A numpy image as a decoded frame (no copy of the array beyond the loader's own).
fn image(array: &PyReadonlyArrayDyn<'_, u8>, loader: &ImageLoader) -> PyResult<Decoded> {
    let shape = array.shape().to_vec();
    let layout = match shape.as_slice() {
        [_, _] => PixelLayout::Mono8,
        [_, _, 3] => PixelLayout::Rgb8,
        other => {
            return Err(err(format!(
                "an image is a uint8 array of shape (H, W) or (H, W, 3), not {other:?}"
            )))
        }
    };
    let (h, w) = (shape[0], shape[1]);
    let data = array
        .as_slice()
        .map_err(|_| err("the image array is not contiguous (use numpy.ascontiguousarray)"))?;
    let dims = (
        u32::try_from(w).map_err(err)?,
        u32::try_from(h).map_err(err)?,
        w * layout.channels(),
    );
    loader
        .from_pixels(layout, dims, data, Path::new("numpy image"))
        .map_err(err)
}

/// A descriptor as numpy: spatial ones (windows x bins) 2-D, global ones 1-D, sparse ones a
/// (cells, values) pair, a combination a list of its parts.
fn description(py: Python<'_>, d: Description) -> PyResult<Py<PyAny>> {
    Ok(match d {
        Description::Spatial(s) => {
            let rows: Vec<Vec<f32>> = (0..s.windows())
                .map(|w| s.as_slice()[w * s.bins()..(w + 1) * s.bins()].to_vec())
                .collect();
            PyArray2::from_vec2(py, &rows)
                .map_err(err)?
                .into_any()
                .unbind()
        }
        Description::Global(v) => PyArray1::from_vec(py, v).into_any().unbind(),
        Description::Sparse(cells) => {
            let (idx, val): (Vec<u64>, Vec<f32>) =
                cells.into_iter().map(|(i, v)| (i as u64, v)).unzip();
            (PyArray1::from_vec(py, idx), PyArray1::from_vec(py, val))
                .into_pyobject(py)?
                .into_any()
                .unbind()
        }
        Description::Parts(parts) => {
            let list: Vec<Py<PyAny>> = parts
                .into_iter()
                .map(|p| description(py, p))
                .collect::<PyResult<_>>()?;
            list.into_pyobject(py)?.into_any().unbind()
        }
    })
}

/// The descriptor of a uint8 image ((H, W) grey or (H, W, 3) RGB) with the descriptor flags
/// as keyword arguments (`descriptor="gist"`, `grid=4`, `crfh="Lxx(8,28)+Lxy(8,28)"`, ...;
/// default spatial CENTRIST): a (windows, bins) array for spatial descriptors, a 1-D array for
/// global ones, a (cells, values) pair for CRFH, a list for a combination.
#[pyfunction]
#[pyo3(signature = (image_array, **settings))]
fn describe(
    py: Python<'_>,
    image_array: PyReadonlyArrayDyn<'_, u8>,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<Py<PyAny>> {
    let descriptor = config(settings)?.descriptor().map_err(err)?;
    let loader = ImageLoader::default();
    let decoded = image(&image_array, &loader)?;
    let d = py
        .detach(|| Describer::new(&descriptor).and_then(|mut d| d.describe_image(&decoded)))
        .map_err(err)?;
    description(py, d)
}

/// Trains a model on the labelled images of `data` (DIR/<class>/* or DIR/train/<class>/*)
/// with the training flags as keyword arguments, on `classes` in that order (all when None);
/// the configuration is recorded in the model as `placekit train` records it, so the same
/// flags give the same model file, byte for byte.
#[pyfunction]
#[pyo3(signature = (data, classes=None, **settings))]
fn train(
    py: Python<'_>,
    data: PathBuf,
    classes: Option<Vec<String>>,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyModel> {
    let config = config(settings)?;
    let model = py
        .detach(|| -> placekit::core::Result<Model> {
            let mut set = ImageSet::training_folder(&data)?;
            if let Some(names) = &classes {
                set = set.restrict(names)?;
            }
            let frames = TrainingFrames::Images {
                set: &set,
                skip_unreadable: false,
            };
            Ok(train_configured(&config, frames, &NoProgress)?.0)
        })
        .map_err(err)?;
    Ok(PyModel {
        inner: Arc::new(model),
    })
}

/// Trains a laser model on scans, as `placekit train --laser-log` does: `laser_log` a CARMEN
/// log (.log, .log.gz), a DR file or a DR folder, or a list of them; `labels` the label files
/// of the CARMEN logs, in order; `split` (`"x:median"`, `"y:12.5"`) and `part` (`"below"` or
/// `"above"`) keep the scans on one side of a line; every `scan_stride`-th labelled scan is
/// used; `max_range` and `lenient` as the CLI's flags; the training flags as keyword
/// arguments (Mozos features and boosting by default). The same arguments give the CLI's
/// model file, byte for byte.
#[pyfunction]
#[pyo3(signature = (laser_log, labels=None, classes=None, split=None, part=None, scan_stride=None, max_range=None, lenient=false, **settings))]
#[allow(clippy::too_many_arguments)]
fn train_scans(
    py: Python<'_>,
    laser_log: &Bound<'_, PyAny>,
    labels: Option<&Bound<'_, PyAny>>,
    classes: Option<Vec<String>>,
    split: Option<String>,
    part: Option<&str>,
    scan_stride: Option<usize>,
    max_range: Option<f32>,
    lenient: bool,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyModel> {
    let mut scans = scan_input(laser_log, labels, split, part, max_range, lenient)?;
    scans.scan_stride = scan_stride.unwrap_or(scans.scan_stride);
    let config = config(settings)?;
    let model = py
        .detach(|| -> placekit::core::Result<Model> {
            let set = scans.read(&NoProgress)?;
            let classes = set.classes(classes.as_deref())?;
            let frames = TrainingFrames::Scans {
                set: &set,
                classes: &classes,
                stride: scans.scan_stride,
            };
            Ok(train_configured(&config, frames, &NoProgress)?.0)
        })
        .map_err(err)?;
    Ok(PyModel {
        inner: Arc::new(model),
    })
}

/// Where the scans of `train_scans` and `exploratory` come from, as the CLI's `--laser-log`,
/// `--labels`, `--split`, `--part`, `--max-range` and `--lenient` say: the library's
/// [`ScanInput`](placekit::scan_input::ScanInput), read as every command reads it.
fn scan_input(
    laser_log: &Bound<'_, PyAny>,
    labels: Option<&Bound<'_, PyAny>>,
    split: Option<String>,
    part: Option<&str>,
    max_range: Option<f32>,
    lenient: bool,
) -> PyResult<placekit::scan_input::ScanInput> {
    let paths = |v: &Bound<'_, PyAny>| -> PyResult<Vec<PathBuf>> {
        match v.extract::<PathBuf>() {
            Ok(p) => Ok(vec![p]),
            Err(_) => v.extract::<Vec<PathBuf>>(),
        }
    };
    let d = placekit::scan_input::ScanInput::default();
    Ok(placekit::scan_input::ScanInput {
        laser_log: paths(laser_log)?,
        labels: labels.map(paths).transpose()?.unwrap_or_default(),
        max_range,
        lenient,
        split: split.map(|s| s.parse()).transpose().map_err(err)?,
        part: part
            .map(str::parse)
            .transpose()
            .map_err(err)?
            .unwrap_or(d.part),
        ..d
    })
}

/// Uršič et al.'s exploratory room categorization, as `placekit eval --protocol exploratory`
/// runs it: the scans as `train_scans` reads them (DR folders: one file per room), `trials`
/// random splits of each category's rooms (`train_fraction` of them for training), a room
/// decided by `room_decision` (`"summary"`: the mean and sd of its scans' descriptors, the
/// paper's; `"vote"`: a majority vote of its scans, training on every `scan_stride`-th scan);
/// `classes` by default the Domestic Rooms categories the data has; the training flags (and
/// `seed`, the splits' seed) as keyword arguments. Returns the `--json` report as a dict: each
/// trial's accuracy and mean success rate, their means and sds, the pooled confusion.
#[pyfunction]
#[pyo3(signature = (laser_log, labels=None, classes=None, trials=None, train_fraction=None, room_decision=None, scan_stride=None, split=None, part=None, max_range=None, lenient=false, **settings))]
#[allow(clippy::too_many_arguments)]
fn exploratory(
    py: Python<'_>,
    laser_log: &Bound<'_, PyAny>,
    labels: Option<&Bound<'_, PyAny>>,
    classes: Option<Vec<String>>,
    trials: Option<usize>,
    train_fraction: Option<f64>,
    room_decision: Option<&str>,
    scan_stride: Option<usize>,
    split: Option<String>,
    part: Option<&str>,
    max_range: Option<f32>,
    lenient: bool,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<Py<PyAny>> {
    let d = EvalRequest::default();
    let mut laser = scan_input(laser_log, labels, split, part, max_range, lenient)?;
    laser.scan_stride = scan_stride.unwrap_or(laser.scan_stride);
    let request = EvalRequest {
        protocol: Some(Protocol::Exploratory),
        laser,
        classes: ClassChoice { classes },
        trials: trials.unwrap_or(d.trials),
        train_fraction: train_fraction.unwrap_or(d.train_fraction),
        room_decision: room_decision
            .map(str::parse)
            .transpose()
            .map_err(err)?
            .unwrap_or(d.room_decision),
        train: trained_as(settings)?,
        ..d
    };
    protocol_dict(py, &request)
}

/// The scene benchmarks' protocol, as `placekit eval --protocol random-splits` runs it:
/// `splits` random splits of every image of `data` (DIR/train and DIR/test pooled, or
/// DIR/<class>/*), `train_per_class` training images per class, the rest tested (split s
/// seeded with `seed + s`, `seed` one of the training flags); a model trained per split with
/// the training flags. Returns the `--json` report as a dict: each split's report, the mean
/// and sd of the accuracies (percent), the pooled report.
#[pyfunction]
#[pyo3(signature = (data, splits=None, train_per_class=None, classes=None, **settings))]
fn random_splits(
    py: Python<'_>,
    data: PathBuf,
    splits: Option<usize>,
    train_per_class: Option<usize>,
    classes: Option<Vec<String>>,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<Py<PyAny>> {
    let d = EvalRequest::default();
    let request = EvalRequest {
        protocol: Some(Protocol::RandomSplits),
        data: Some(data),
        splits: splits.unwrap_or(d.splits),
        train_per_class: train_per_class.unwrap_or(d.train_per_class),
        classes: ClassChoice { classes },
        train: trained_as(settings)?,
        ..d
    };
    protocol_dict(py, &request)
}

/// The VPC protocol, as `placekit eval --protocol leave-one-group-out` runs it: `data` is
/// DIR/<group>/<class>/*; for each group a model is trained on the others (the training flags
/// as keyword arguments) and tested on it. Returns the `--json` report as a dict: per group
/// and class, and the mean over groups.
#[pyfunction]
#[pyo3(signature = (data, classes=None, **settings))]
fn leave_one_group_out(
    py: Python<'_>,
    data: PathBuf,
    classes: Option<Vec<String>>,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<Py<PyAny>> {
    let request = EvalRequest {
        protocol: Some(Protocol::LeaveOneGroupOut),
        data: Some(data),
        classes: ClassChoice { classes },
        train: trained_as(settings)?,
        ..EvalRequest::default()
    };
    protocol_dict(py, &request)
}

/// Pronobis et al.'s protocol, as `placekit eval --protocol sequence-pairs` runs it: for every
/// ordered pair of the labelled sequence files `sequences`, a model trained on the first
/// (the training flags as keyword arguments) and run along the second, per frame and with
/// its temporal integration. Returns the `--json` report as a dict.
#[pyfunction]
#[pyo3(signature = (sequences, **settings))]
fn sequence_pairs(
    py: Python<'_>,
    sequences: Vec<PathBuf>,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<Py<PyAny>> {
    let request = EvalRequest {
        protocol: Some(Protocol::SequencePairs),
        sequence: sequences,
        train: trained_as(settings)?,
        ..EvalRequest::default()
    };
    protocol_dict(py, &request)
}

/// The training settings of keyword arguments (no configuration file).
fn trained_as(settings: Option<&Bound<'_, PyDict>>) -> PyResult<TrainSettings> {
    Ok(TrainSettings {
        settings: config(settings)?,
        ..TrainSettings::default()
    })
}

/// Runs the evaluation `request` as `placekit eval` does (the library's `evaluate`), with the
/// GIL released, and hands its report to Python as the dict of its `--json` text.
fn protocol_dict(py: Python<'_>, request: &EvalRequest) -> PyResult<Py<PyAny>> {
    let json = py
        .detach(|| -> placekit::core::Result<String> {
            request.check()?;
            let mut outcome = placekit::eval::report::Outcome::new();
            placekit::evaluation::evaluate(request, &mut outcome, &NoProgress)?;
            outcome.json().map(str::to_string).ok_or_else(|| {
                placekit::core::Error::InvalidData("the evaluation gave no report".into())
            })
        })
        .map_err(err)?;
    from_json(py, &json)
}

/// Runs `work` with the GIL released and hands its report to Python as a dict (through JSON,
/// so that the keys are the CLI's `--json` keys).
fn report_dict<R: serde::Serialize>(
    py: Python<'_>,
    work: impl FnOnce() -> placekit::core::Result<R> + Send,
) -> PyResult<Py<PyAny>> {
    let json = py
        .detach(|| -> placekit::core::Result<String> {
            serde_json::to_string(&work()?)
                .map_err(|e| placekit::core::Error::InvalidData(e.to_string()))
        })
        .map_err(err)?;
    from_json(py, &json)
}

/// Reads an image file (JPEG, PNG, PPM/PGM) as a uint8 numpy array: (H, W) with `grey=True`
/// (BT.601, as every grey descriptor reads files), else (H, W, 3) RGB.
#[pyfunction]
#[pyo3(signature = (path, grey=false))]
fn read_image(py: Python<'_>, path: PathBuf, grey: bool) -> PyResult<Py<PyAny>> {
    let loader = ImageLoader::default();
    let (w, h, pixels, channels) = py
        .detach(
            || -> placekit::core::Result<(usize, usize, Vec<u8>, usize)> {
                let d = loader.load(&path)?;
                Ok(if grey {
                    let g = d.into_gray()?;
                    (g.width(), g.height(), g.into_vec(), 1)
                } else {
                    let rgb = d.rgb()?;
                    (rgb.width(), rgb.height(), rgb.as_slice().to_vec(), 3)
                })
            },
        )
        .map_err(err)?;
    let flat = PyArray1::from_vec(py, pixels);
    let shape: Vec<usize> = if channels == 1 {
        vec![h, w]
    } else {
        vec![h, w, 3]
    };
    Ok(flat.reshape(shape)?.into_any().unbind())
}

/// Reads a model file.
#[pyfunction]
fn load(py: Python<'_>, path: PathBuf) -> PyResult<PyModel> {
    let model = py
        .detach(|| model_file::load_for_inference(&path))
        .map_err(err)?;
    Ok(PyModel {
        inner: Arc::new(model),
    })
}

/// A run's two reports, `{"filtered": ..., "unfiltered": ...}` (`evaluate_sequence`,
/// `evaluate_scans`).
fn run_reports(run: &placekit::experiment::SequenceRun) -> serde_json::Value {
    serde_json::json!({
        "filtered": run.filtered.report(),
        "unfiltered": run.unfiltered.report(),
        "calibration": placekit::evaluation::RunCalibration::of(&[run]),
    })
}

/// A frame's answer as a dict: `predicted`, `filtered` (class names), `posterior`,
/// `filtered_posterior` (numpy, per class, in `classes` order).
fn answer(
    py: Python<'_>,
    classes: &placekit::core::ClassSet,
    o: &FrameOutput,
) -> PyResult<Py<PyAny>> {
    let d = pyo3::types::PyDict::new(py);
    d.set_item("predicted", classes.name(o.predicted))?;
    d.set_item("filtered", classes.name(o.filtered))?;
    d.set_item("posterior", PyArray1::from_vec(py, o.posterior()))?;
    d.set_item(
        "filtered_posterior",
        PyArray1::from_vec(py, o.filtered_posterior()),
    )?;
    Ok(d.into_any().unbind())
}

/// A scan from numpy `ranges` (metres) and its beams' (first angle, step, maximum range).
fn numpy_scan(
    ranges: &numpy::PyReadonlyArray1<'_, f32>,
    (start_angle, angle_step, max_range): (f32, f32, f32),
    timestamp: f64,
) -> PyResult<placekit::laser::Scan> {
    let ranges = ranges
        .as_slice()
        .map_err(|_| err("the ranges are not contiguous"))?
        .to_vec();
    let geometry = placekit::laser::ScanGeometry {
        beams: ranges.len(),
        start_angle,
        angle_step,
        max_range,
    };
    placekit::laser::Scan::new(ranges, geometry, timestamp, None).map_err(err)
}

/// A trained placekit model (the whole pipeline: image settings, descriptor, codebooks,
/// classifier, temporal integration).
#[pyclass(name = "Model", module = "placekit", frozen)]
struct PyModel {
    inner: Arc<Model>,
}

#[pymethods]
impl PyModel {
    /// The class names, in the order of every posterior.
    #[getter]
    fn classes(&self) -> Vec<String> {
        self.inner.classes().names().to_vec()
    }

    /// The training configuration the model records (TOML, the flags' keys), or None.
    #[getter]
    fn config(&self) -> Option<String> {
        self.inner.provenance().config.clone()
    }

    /// A line a stage (provenance, classes, descriptor, codebook, classifier, temporal
    /// integration, images): `placekit describe-model`'s text after its first line.
    fn summary(&self) -> String {
        placekit::summary::model(&self.inner)
    }

    /// Writes the model file (atomically).
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| model_file::save(&self.inner, &path))
            .map_err(err)
    }

    /// The model file's bytes.
    fn to_bytes(&self, py: Python<'_>) -> PyResult<Vec<u8>> {
        py.detach(|| model_file::to_bytes(&self.inner)).map_err(err)
    }

    /// Classifies one image on its own (no temporal integration): a dict as `Stream.push`.
    fn classify(
        &self,
        py: Python<'_>,
        image_array: PyReadonlyArrayDyn<'_, u8>,
    ) -> PyResult<Py<PyAny>> {
        let decoded = image(&image_array, self.inner.image_loader())?;
        let post = py
            .detach(|| -> placekit::core::Result<Vec<f64>> {
                let d = self.inner.describer()?.describe_image(&decoded)?;
                let ll = self.inner.description_log_likelihood(&d)?;
                Ok(self.inner.log_posterior(&ll))
            })
            .map_err(err)?;
        let predicted = placekit::core::logspace::arg_max(&post);
        let o = FrameOutput {
            predicted,
            log_posterior: post.clone(),
            filtered: predicted,
            filtered_log_posterior: post,
        };
        answer(py, self.inner.classes(), &o)
    }

    /// A stream over frames: the model's own temporal integration, or the one the temporal
    /// flags ask for (`integrate="bayes"`, `p_stay=0.99`, `integrate="window:50"`,
    /// `reset="auto"`, `integrate="none"`).
    #[pyo3(signature = (**settings))]
    fn stream(&self, settings: Option<&Bound<'_, PyDict>>) -> PyResult<PyStream> {
        let model = match config(settings)?.temporal().map_err(err)? {
            Some(t) => {
                let mut m = (*self.inner).clone();
                m.set_temporal(t).map_err(err)?;
                Arc::new(m)
            }
            None => self.inner.clone(),
        };
        Ok(PyStream {
            stream: std::sync::Mutex::new(Stream::shared(model.clone()).map_err(err)?),
            model,
        })
    }

    /// Evaluates on the test images of `data` (DIR/test/<class>/* or DIR/<class>/*): the
    /// report `eval --json` writes, as a dict (`mean_class_accuracy`, `overall_accuracy`,
    /// `per_class`, `confusion`, ...).
    #[pyo3(signature = (data, classes=None))]
    fn evaluate(
        &self,
        py: Python<'_>,
        data: PathBuf,
        classes: Option<Vec<String>>,
    ) -> PyResult<Py<PyAny>> {
        report_dict(py, || {
            let mut set = ImageSet::test_folder(&data)?;
            if let Some(names) = &classes {
                set = set.restrict(names)?;
            }
            let c = placekit::experiment::evaluate_images(&self.inner, &set, &NoProgress)?;
            Ok(c.report())
        })
    }

    /// The accuracy-vs-L sweep of `eval --sweep-window` over labelled sequence files: each
    /// sequence's frames classified once, then integrated by a window of every length of
    /// `windows` (numbers of frames, or "inf") for every reset mode of `resets` ("none",
    /// "oracle", "auto" with the CUSUM settings), against the Bayesian filter and single
    /// frames. Returns `--json`'s report as a dict (mean over sequences of the mean class
    /// accuracy, 0..1).
    #[pyo3(signature = (sequences, windows, resets=None, classes=None, cusum_drift=None, cusum_threshold=None))]
    #[allow(clippy::too_many_arguments)]
    fn sweep_window(
        &self,
        py: Python<'_>,
        sequences: Vec<PathBuf>,
        windows: Vec<Bound<'_, PyAny>>,
        resets: Option<Vec<String>>,
        classes: Option<Vec<String>>,
        cusum_drift: Option<f64>,
        cusum_threshold: Option<f64>,
    ) -> PyResult<Py<PyAny>> {
        use placekit::spec::{ResetChoice, WindowLength};
        use placekit::window_sweep::{window_sweep, SweepSettings};
        let lengths = windows
            .iter()
            .map(|w| -> PyResult<WindowLength> {
                let text: String = match w.extract::<usize>() {
                    Ok(n) => n.to_string(),
                    Err(_) => w.str()?.extract()?,
                };
                text.parse().map_err(err)
            })
            .collect::<PyResult<Vec<_>>>()?;
        let resets = match resets {
            Some(names) => names
                .iter()
                .map(|r| r.parse::<ResetChoice>().map_err(err))
                .collect::<PyResult<Vec<_>>>()?,
            None => EvalRequest::default().sweep_reset,
        };
        let mut cusum = placekit::temporal::ChangePointParams::default();
        cusum.drift = cusum_drift.unwrap_or(cusum.drift);
        cusum.threshold = cusum_threshold.unwrap_or(cusum.threshold);
        let settings = SweepSettings {
            lengths,
            resets,
            cusum,
        };
        report_dict(py, || {
            let scored = classes.as_deref();
            let evidence = sequences
                .iter()
                .map(|p| {
                    placekit::experiment::read_sequence_evidence(
                        &self.inner,
                        p,
                        scored,
                        &NoProgress,
                    )
                })
                .collect::<placekit::core::Result<Vec<_>>>()?;
            window_sweep(&self.inner, &evidence, &settings, scored, None)
        })
    }

    /// Runs the model along a labelled sequence file (CSV, VPC label.txt, COLD places.lst):
    /// `{"unfiltered": report, "filtered": report}`, per frame and with the model's temporal
    /// integration.
    fn evaluate_sequence(&self, py: Python<'_>, path: PathBuf) -> PyResult<Py<PyAny>> {
        report_dict(py, || {
            let seq = Sequence::read(&path)?;
            let run = placekit::experiment::run(&self.inner, &seq, None, &NoProgress)?;
            Ok(run_reports(&run))
        })
    }

    /// Runs a laser model along scans, as `placekit eval --model M --laser-log` does: the scans
    /// as `train_scans` reads them (`split` and `part` keep one side of a line: with the
    /// training's split and the other part, the single-shot protocol). Returns
    /// `{"unfiltered": report, "filtered": report}`, per scan and with the model's temporal
    /// integration.
    #[pyo3(signature = (laser_log, labels=None, split=None, part=None, max_range=None, lenient=false))]
    #[allow(clippy::too_many_arguments)]
    fn evaluate_scans(
        &self,
        py: Python<'_>,
        laser_log: &Bound<'_, PyAny>,
        labels: Option<&Bound<'_, PyAny>>,
        split: Option<String>,
        part: Option<&str>,
        max_range: Option<f32>,
        lenient: bool,
    ) -> PyResult<Py<PyAny>> {
        let scans = scan_input(laser_log, labels, split, part, max_range, lenient)?;
        report_dict(py, || {
            let run = placekit::experiment::run(
                &self.inner,
                &scans.read(&NoProgress)?,
                None,
                &NoProgress,
            )?;
            Ok(run_reports(&run))
        })
    }

    /// The Rust stream over `frames` (a list of images), timed in Rust: the baseline of the
    /// Python-overhead benchmark. Returns the seconds spent and the filtered class names.
    fn _time_rust_stream(
        &self,
        py: Python<'_>,
        frames: Vec<PyReadonlyArrayDyn<'_, u8>>,
    ) -> PyResult<(f64, Vec<String>)> {
        let decoded: Vec<Decoded> = frames
            .iter()
            .map(|f| image(f, self.inner.image_loader()))
            .collect::<PyResult<_>>()?;
        py.detach(|| -> placekit::core::Result<(f64, Vec<String>)> {
            let mut s = self.inner.stream()?;
            let t = std::time::Instant::now();
            let mut names = Vec::with_capacity(decoded.len());
            for d in &decoded {
                let o = s.push_frame(placekit::Frame::Decoded(d))?;
                names.push(self.inner.classes().name(o.filtered).to_string());
            }
            Ok((t.elapsed().as_secs_f64(), names))
        })
        .map_err(err)
    }
}

/// A model running over a sequence of frames, with its temporal integrator.
#[pyclass(name = "Stream", module = "placekit", frozen)]
struct PyStream {
    stream: std::sync::Mutex<Stream<Arc<Model>>>,
    model: Arc<Model>,
}

impl PyStream {
    fn lock(&self) -> PyResult<std::sync::MutexGuard<'_, Stream<Arc<Model>>>> {
        self.stream
            .lock()
            .map_err(|_| err("the stream failed in another thread"))
    }
}

#[pymethods]
impl PyStream {
    /// Classifies the next frame: a dict with `predicted` and `posterior` (this frame alone),
    /// `filtered` and `filtered_posterior` (the integrator's belief).
    fn push(&self, py: Python<'_>, image_array: PyReadonlyArrayDyn<'_, u8>) -> PyResult<Py<PyAny>> {
        let decoded = image(&image_array, self.model.image_loader())?;
        let o = py.detach(|| -> PyResult<FrameOutput> {
            self.lock()?
                .push_frame(placekit::Frame::Decoded(&decoded))
                .map_err(err)
        })?;
        answer(py, self.model.classes(), &o)
    }

    /// Classifies the next laser scan (a laser model): `ranges` in metres (float32, one per
    /// beam; inf or >= `max_range` for no return), the first beam's angle and the step between
    /// beams in radians; the same dict as `push`. The beams must be the model's training beams.
    #[pyo3(signature = (ranges, start_angle, angle_step, max_range, timestamp=0.0))]
    fn push_scan(
        &self,
        py: Python<'_>,
        ranges: numpy::PyReadonlyArray1<'_, f32>,
        start_angle: f32,
        angle_step: f32,
        max_range: f32,
        timestamp: f64,
    ) -> PyResult<Py<PyAny>> {
        let scan = numpy_scan(&ranges, (start_angle, angle_step, max_range), timestamp)?;
        let o =
            py.detach(|| -> PyResult<FrameOutput> { self.lock()?.push_scan(&scan).map_err(err) })?;
        answer(py, self.model.classes(), &o)
    }

    /// Forgets the temporal evidence (a new recording, a known place change).
    fn reset(&self) -> PyResult<()> {
        self.lock()?.reset();
        Ok(())
    }
}

/// Several models (a camera's and a laser's) fused into one belief, frame by frame, each frame
/// at its own time stamp: `FusedStream(fusion="fusion.toml")` (a file of `placekit eval
/// --save-fusion`) or `FusedStream(models=[...], class_map={"entrance_hall": "corridor"})`.
#[pyclass(name = "FusedStream", module = "placekit", frozen)]
struct PyFusedStream {
    stream: std::sync::Mutex<placekit::fusion::FusedStream>,
    classes: placekit::core::ClassSet,
}

impl PyFusedStream {
    fn lock(&self) -> PyResult<std::sync::MutexGuard<'_, placekit::fusion::FusedStream>> {
        self.stream
            .lock()
            .map_err(|_| err("the stream failed in another thread"))
    }
}

#[pymethods]
impl PyFusedStream {
    #[new]
    #[pyo3(signature = (fusion=None, models=None, class_map=None))]
    fn new(
        fusion: Option<PathBuf>,
        models: Option<Vec<PathBuf>>,
        class_map: Option<std::collections::BTreeMap<String, String>>,
    ) -> PyResult<Self> {
        let pairs: Vec<String> = class_map
            .unwrap_or_default()
            .into_iter()
            .map(|(a, b)| format!("{a}={b}"))
            .collect();
        let config = placekit::fusion::FusionConfig::of_flags(
            fusion.as_deref(),
            &models.unwrap_or_default(),
            &pairs,
        )
        .map_err(err)?;
        let stream = placekit::fusion::FusedStream::from_config(&config).map_err(err)?;
        Ok(PyFusedStream {
            classes: stream.classes().clone(),
            stream: std::sync::Mutex::new(stream),
        })
    }

    /// The fused class names, in the order of every posterior.
    #[getter]
    fn classes(&self) -> Vec<String> {
        self.classes.names().to_vec()
    }

    /// Model `model`'s image (a camera model) at `time` seconds; a dict as `Stream.push`'s,
    /// over the fused classes (`predicted` from every model's latest frame, `filtered` the
    /// fused belief).
    #[pyo3(signature = (model, image_array, time))]
    fn push(
        &self,
        py: Python<'_>,
        model: usize,
        image_array: PyReadonlyArrayDyn<'_, u8>,
        time: f64,
    ) -> PyResult<Py<PyAny>> {
        let loader = {
            let s = self.lock()?;
            let m = s
                .model(model)
                .ok_or_else(|| err(format!("no model {model} in the fusion")))?;
            m.image_loader().clone()
        };
        let decoded = image(&image_array, &loader)?;
        let o = py.detach(|| -> PyResult<FrameOutput> {
            self.lock()?
                .push_frame(model, time, placekit::Frame::Decoded(&decoded))
                .map_err(err)
        })?;
        answer(py, &self.classes, &o)
    }

    /// Model `model`'s laser scan (a laser model) at `timestamp` seconds, as
    /// `Stream.push_scan`; the same dict as `push`.
    #[pyo3(signature = (model, ranges, start_angle, angle_step, max_range, timestamp))]
    #[allow(clippy::too_many_arguments)]
    fn push_scan(
        &self,
        py: Python<'_>,
        model: usize,
        ranges: numpy::PyReadonlyArray1<'_, f32>,
        start_angle: f32,
        angle_step: f32,
        max_range: f32,
        timestamp: f64,
    ) -> PyResult<Py<PyAny>> {
        let scan = numpy_scan(&ranges, (start_angle, angle_step, max_range), timestamp)?;
        let o = py.detach(|| -> PyResult<FrameOutput> {
            self.lock()?
                .push_frame(model, timestamp, placekit::Frame::Scan(&scan))
                .map_err(err)
        })?;
        answer(py, &self.classes, &o)
    }

    /// Forgets everything (a new run).
    fn reset(&self) -> PyResult<()> {
        self.lock()?.reset();
        Ok(())
    }
}

/// The native part of the `placekit` package (`import placekit`).
/// A segmented map with a category per room (`label_map`).
#[pyclass(name = "LabelledMap", module = "placekit", frozen)]
struct PyLabelledMap {
    inner: placekit::room_labels::LabelledMap,
}

#[pymethods]
impl PyLabelledMap {
    /// The room at (`x`, `y`), metres in the map's frame, as a dict (`room`, `category`,
    /// `confidence`; category None for a room no scan saw), or None off every room.
    fn lookup(&self, py: Python<'_>, x: f64, y: f64) -> PyResult<Option<Py<PyAny>>> {
        self.inner
            .lookup(x, y)
            .map(|p| {
                let d = PyDict::new(py);
                d.set_item("room", p.room)?;
                d.set_item("category", p.category)?;
                d.set_item("confidence", p.confidence)?;
                Ok(d.into_any().unbind())
            })
            .transpose()
    }

    /// The rooms (id, area, centre, category, confidence, scans, true category), doorways
    /// and score, as `placekit map --json` prints them.
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        from_json(py, &self.inner.to_json().to_string())
    }

    /// Writes the rooms as GeoJSON polygons in metres.
    fn save_geojson(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| self.inner.write_geojson(&path)).map_err(err)
    }

    /// Draws the labelled map as a PNG (rooms by category, doorways, the path).
    fn save_picture(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| self.inner.write_picture(&path)).map_err(err)
    }

    /// Writes the room ids as a 16-bit PNG with its YAML (each room's category listed).
    fn save_room_ids(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| self.inner.write_room_ids(&path)).map_err(err)
    }
}

/// `placekit map`: the rooms of a map labelled by `model` from the scans of `laser_log`
/// (corrected logs with poses; `labels`, `split`, `part` as `train_scans` reads them) or, with
/// `simulate`, from scans simulated in each room (`map` alone is then enough); the map built
/// from the scans unless `map` (a ROS map YAML or a grey image at `resolution`) is given;
/// cut by `method` (voronoi, morphological, distance); rooms decided by `room_decision`
/// (mean, vote, product).
#[pyfunction]
#[pyo3(signature = (model, laser_log=None, labels=None, split=None, part=None, map=None, resolution=None, method=None, room_decision=None, simulate=false, seed=0))]
#[allow(clippy::too_many_arguments)]
fn label_map(
    py: Python<'_>,
    model: &PyModel,
    laser_log: Option<&Bound<'_, PyAny>>,
    labels: Option<&Bound<'_, PyAny>>,
    split: Option<String>,
    part: Option<&str>,
    map: Option<PathBuf>,
    resolution: Option<f64>,
    method: Option<&str>,
    room_decision: Option<&str>,
    simulate: bool,
    seed: u64,
) -> PyResult<PyLabelledMap> {
    use placekit::room_labels::{MapRequest, RoomLabelParams, SimulatedScans};
    let input = match laser_log {
        Some(l) => scan_input(l, labels, split, part, None, false)?,
        None => placekit::scan_input::ScanInput::default(),
    };
    let method = placekit::map::Method::parse(method.unwrap_or("voronoi")).map_err(err)?;
    let rule = placekit::map::room_category::Aggregation::parse(room_decision.unwrap_or("mean"))
        .map_err(err)?;
    let request = MapRequest {
        input,
        map,
        resolution,
        save_map: None,
        segment: placekit::map::SegmentParams::of(method),
        labels: RoomLabelParams {
            rule,
            ..Default::default()
        },
        simulate: simulate.then(|| SimulatedScans {
            seed,
            ..Default::default()
        }),
        camera: None,
    };
    let model = model.inner.clone();
    let inner = py
        .detach(|| placekit::room_labels::label_map(&model, &request, &NoProgress))
        .map_err(err)?;
    Ok(PyLabelledMap { inner })
}

#[pymodule]
fn _placekit(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("PlacekitError", m.py().get_type::<PlacekitError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<PyModel>()?;
    m.add_class::<PyStream>()?;
    m.add_class::<PyFusedStream>()?;
    m.add_class::<PyLabelledMap>()?;
    m.add_function(wrap_pyfunction!(label_map, m)?)?;
    m.add_function(wrap_pyfunction!(describe, m)?)?;
    m.add_function(wrap_pyfunction!(train, m)?)?;
    m.add_function(wrap_pyfunction!(train_scans, m)?)?;
    m.add_function(wrap_pyfunction!(exploratory, m)?)?;
    m.add_function(wrap_pyfunction!(random_splits, m)?)?;
    m.add_function(wrap_pyfunction!(leave_one_group_out, m)?)?;
    m.add_function(wrap_pyfunction!(sequence_pairs, m)?)?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(read_image, m)?)?;
    Ok(())
}
