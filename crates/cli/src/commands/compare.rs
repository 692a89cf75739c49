//! `placekit compare`: paired t-tests between protocol reports.

use anyhow::{Context, Result};
use placekit::exploratory::ExploratoryReport;

use crate::args::CompareCmd;
use crate::usage::usage;

/// `compare`: means and paired t-tests between protocol reports.
pub(crate) fn compare(c: CompareCmd) -> Result<()> {
    let reports: Vec<ExploratoryReport> = c
        .reports
        .iter()
        .map(|p| -> Result<ExploratoryReport> {
            let text =
                placekit::core::bounded_read::read_text(p, placekit::core::bounded_read::DOCUMENT)?;
            serde_json::from_str(&text)
                .with_context(|| format!("{}: not an exploratory report", p.display()))
        })
        .collect::<Result<_>>()?;
    let first = &reports[0];
    for (p, r) in c.reports.iter().zip(&reports) {
        if r.trials.len() != first.trials.len() || r.seed != first.seed {
            return Err(usage(format!(
                "{}: {} trials with seed {}; {} has {} with seed {}: the t-test pairs the same trials",
                p.display(),
                r.trials.len(),
                r.seed,
                c.reports[0].display(),
                first.trials.len(),
                first.seed
            )));
        }
    }
    let name = |i: usize| {
        c.reports[i]
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    outln!(
        "{:<28} {:>18} {:>22}",
        "report",
        "accuracy (%)",
        "mean success rate (%)"
    );
    for (i, r) in reports.iter().enumerate() {
        outln!(
            "{:<28} {:>10.2} ± {:<5.2} {:>14.2} ± {:<5.2}",
            name(i),
            100.0 * r.accuracy.0,
            100.0 * r.accuracy.1,
            100.0 * r.mean_success_rate.0,
            100.0 * r.mean_success_rate.1
        );
    }
    outln!(
        "\npaired t-tests at alpha = {}: above the diagonal accuracy, below it mean success rate;",
        c.alpha
    );
    outln!("+ the two are statistically equivalent (null not rejected), - they differ");
    let n = reports.len();
    out!("{:<28}", "");
    for j in 0..n {
        out!(" {:>4}", j + 1);
    }
    outln!();
    for i in 0..n {
        out!("{:<28}", format!("{} {}", i + 1, name(i)));
        for j in 0..n {
            let cell = if i == j {
                ".".to_string()
            } else {
                let pick = |r: &ExploratoryReport| -> Vec<f64> {
                    r.trials
                        .iter()
                        .map(|t| {
                            if i < j {
                                t.accuracy
                            } else {
                                t.mean_success_rate
                            }
                        })
                        .collect()
                };
                let t =
                    placekit::eval::stats::paired_t_test(&pick(&reports[i]), &pick(&reports[j]))?;
                if t.rejects(c.alpha) { "-" } else { "+" }.to_string()
            };
            out!(" {cell:>4}");
        }
        outln!();
    }
    Ok(())
}
