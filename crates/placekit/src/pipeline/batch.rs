//! Describing many frames at once: image files or scans, in parallel, one describer per
//! worker (what training and the evaluation protocols feed their classifiers).

use placekit_core::{Error, Result};
use placekit_laser::Scan;
use placekit_vision::decode::ImageLoader;
use rayon::prelude::*;

use crate::describe::{Describer, Description, Descriptor};
use crate::progress::Progress;

/// Describes every file of `paths` in parallel (one describer per worker).
pub(crate) fn describe_files(
    descriptor: &Descriptor,
    loader: &ImageLoader,
    paths: &[&std::path::Path],
    progress: &dyn Progress,
) -> Result<Vec<Description>> {
    describe_files_as(descriptor, loader, paths, false, progress)
}

/// [`describe_files`] of the images or of their mirrors.
pub(crate) fn describe_files_as(
    descriptor: &Descriptor,
    loader: &ImageLoader,
    paths: &[&std::path::Path],
    mirror: bool,
    progress: &dyn Progress,
) -> Result<Vec<Description>> {
    describe_files_each(descriptor, loader, paths, mirror, progress)?
        .into_iter()
        .collect()
}

/// [`describe_files_as`] that goes on past unreadable files: one result per file.
pub(crate) fn describe_files_each(
    descriptor: &Descriptor,
    loader: &ImageLoader,
    paths: &[&std::path::Path],
    mirror: bool,
    progress: &dyn Progress,
) -> Result<Vec<Result<Description>>> {
    descriptor.check()?;
    Describer::new(descriptor)?;
    Ok(paths
        .par_iter()
        .map_init(
            || Describer::new(descriptor),
            |d, path| {
                let d = d.as_mut().map_err(|e| Error::InvalidData(e.to_string()))?;
                let out = d.describe_file_as(loader, path, mirror);
                progress.advance(1);
                out
            },
        )
        .collect())
}

/// Describes every scan in parallel (one describer per worker).
pub(crate) fn describe_scans(
    descriptor: &Descriptor,
    scans: &[&Scan],
    progress: &dyn Progress,
) -> Result<Vec<Description>> {
    descriptor.check()?;
    scans
        .par_iter()
        .enumerate()
        .map_init(
            || Describer::new(descriptor),
            |d, (i, scan)| {
                let d = d.as_mut().map_err(|e| Error::InvalidData(e.to_string()))?;
                let out = d
                    .describe_scan(scan)
                    .map_err(|e| Error::InvalidData(format!("scan {i}: {e}")));
                progress.advance(1);
                out
            },
        )
        .collect()
}
