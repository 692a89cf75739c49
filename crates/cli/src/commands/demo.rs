//! `placekit demo`: the whole pipeline on a synthetic world the project draws itself, images
//! and scans.

use anyhow::{Context, Result};
use placekit::Progress as _;

use crate::args::DemoCmd;
use crate::progress::Bars;

pub(crate) fn demo(c: DemoCmd, bars: &Bars) -> Result<()> {
    let params = placekit::demo::DemoParams {
        seed: c.seed.unwrap_or(placekit::demo::DemoParams::default().seed),
        ..Default::default()
    };
    if let Some(out) = &c.out {
        std::fs::create_dir_all(out).with_context(|| format!("{}", out.display()))?;
    }
    let r = placekit::demo::run(&params, c.out.as_deref(), bars)?;
    bars.finish();
    outln!(
        "placekit demo: a SYNTHETIC world of {} procedurally drawn room types.",
        r.model.classes().len()
    );
    outln!(
        "Trained the VPC pipeline (spatial CENTRIST, k-means++ K = {} per sub-window, naive Bayes) on {} images,",
        params.k,
        params.train_per_class * r.model.classes().len()
    );
    outln!(
        "then toured {} frames ({}% non-characteristic wall views, unlabelled transitions).\n",
        r.tour_frames,
        (params.uninformative * 100.0).round()
    );
    outln!("per frame, without the Bayesian filter:");
    out!("{}", r.unfiltered.table());
    outln!("\nwith the Bayesian filter (p_stay = 0.99):");
    out!("{}", r.filtered.table());
    let laser = placekit::demo::run_laser(
        &placekit::demo::LaserDemoParams {
            seed: c
                .seed
                .unwrap_or(placekit::demo::LaserDemoParams::default().seed),
            ..Default::default()
        },
        c.out.as_deref(),
        bars,
    )?;
    bars.finish();
    outln!(
        "\nLaser: Mozos et al.'s scan features and boosted stumps, trained on room tours of {} generated",
        placekit::demo::LaserDemoParams::default().train_apartments
    );
    outln!(
        "apartments (simulated Hokuyo URG-04LX), then a walk of {} scans through another apartment.\n",
        laser.tour_frames
    );
    outln!("per scan, without the Bayesian filter:");
    out!("{}", laser.unfiltered.table());
    outln!("\nwith the Bayesian filter (p_stay = 0.99):");
    out!("{}", laser.filtered.table());
    outln!("\nThese images and apartments are drawings, not real data; accuracy on real data is in docs/experiments.md.");
    match &c.out {
        Some(out) => {
            outln!("Files written to {}. Try:", out.display());
            outln!("  placekit eval --model {0}/model.placekit --sequence {0}/tour.csv --plot {0}/tour.png", out.display());
            outln!(
                "  placekit train --data {0}/train --out {0}/again.placekit --k 16",
                out.display()
            );
            outln!(
                "  placekit eval --model {0}/laser.placekit --laser-log {0}/laser-tour.txt --plot {0}/laser-tour.png",
                out.display()
            );
        }
        None => outln!(
            "Run `placekit demo --out DIR` to write the images, tour, model and timeline plot."
        ),
    }
    Ok(())
}
