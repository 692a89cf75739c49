//! The Freiburg 079 log (the real labelled laser log), for the placekit crate's tests.

/// The Freiburg 079 log with its per-scan labels, under `data`.
pub fn freiburg_079(data: &std::path::Path) -> placekit::eval::dataset::ScanSet {
    let dir = data.join("laser/carmen");
    placekit::eval::dataset::ScanSet::from_carmen(
        &dir.join("freiburg-079-corrected.log.gz"),
        Some(&dir.join("freiburg-079-place-labels.csv")),
        Default::default(),
    )
    .expect("the Freiburg 079 log and its labels read")
}

/// The scans of `set` with x below the median pose, and the others (Mozos et al.'s split of
/// building 079).
pub fn median_halves(
    set: &placekit::eval::dataset::ScanSet,
) -> (
    placekit::eval::dataset::ScanSet,
    placekit::eval::dataset::ScanSet,
) {
    let x = |i: usize| set.scans[i].pose.expect("a corrected log has poses").x;
    let mut xs: Vec<f64> = (0..set.len()).map(x).collect();
    xs.sort_by(f64::total_cmp);
    let median = xs[xs.len() / 2];
    let (left, right): (Vec<usize>, Vec<usize>) = (0..set.len()).partition(|&i| x(i) < median);
    (set.select(&left), set.select(&right))
}
