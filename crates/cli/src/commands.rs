//! One function per subcommand; each calls the library and prints.

use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use placekit::eval::dataset::folder::list_images;
use placekit::eval::dataset::tour::{build_tour, TourParams};
use placekit::eval::dataset::{Frame, ImageSet, Sequence};
use placekit::eval::plot::{timeline, Track};
use placekit::eval::protocol::aggregate_groups;
use placekit::experiment::{evaluate_images, leave_one_group_out, run_sequence};
use placekit::learn::kmeans::KMeansParams;
use placekit::learn::naive_bayes::{NaiveBayesParams, Prior};
use placekit::temporal::BayesFilterParams;
use placekit::vision::centrist::{CentristExtractor, CentristParams};
use placekit::vision::decode::ImageLoader;
use placekit::{model_file, Model, TemporalModel, TrainParams};

use crate::args::*;
use crate::output::{write_json, FrameWriter, SequenceReport};
use crate::progress::Bars;

/// An error in how the command was called (exit code 2).
#[derive(Debug)]
pub struct UsageError(pub String);

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

fn usage(msg: impl Into<String>) -> anyhow::Error {
    UsageError(msg.into()).into()
}

pub fn run(cli: Cli) -> Result<()> {
    let bars = Bars::new(cli.quiet);
    match cli.command {
        Command::Train(c) => train(c, &bars),
        Command::Eval(c) => eval(c, &bars),
        Command::Classify(c) => classify(c, &bars),
        Command::Describe(c) => describe(c),
        Command::DescribeModel(c) => describe_model(c),
        Command::MakeTour(c) => make_tour(c),
        Command::Demo(c) => demo(c, &bars),
    }
}

fn train_params(m: &ModelArgs) -> TrainParams {
    TrainParams {
        image: ImageLoader {
            max_pixels: m.max_pixels,
            width: m.width,
        },
        centrist: CentristParams {
            sobel: !m.no_sobel,
            grid: m.grid,
            drop_extremes: m.drop_extremes,
        },
        kmeans: KMeansParams {
            k: m.k,
            max_iter: m.max_iter,
            seed: m.seed,
        },
        naive_bayes: NaiveBayesParams {
            alpha: m.alpha,
            prior: match m.prior {
                PriorArg::Uniform => Prior::Uniform,
                PriorArg::Empirical => Prior::Empirical,
            },
        },
        temporal: if m.no_filter {
            TemporalModel::None
        } else {
            TemporalModel::BayesFilter(BayesFilterParams {
                p_stay: m.p_stay.unwrap_or(BayesFilterParams::default().p_stay),
            })
        },
    }
}

fn restrict(set: ImageSet, classes: &ClassArgs) -> Result<ImageSet> {
    Ok(match &classes.classes {
        Some(names) => set.restrict(names)?,
        None => set,
    })
}

fn class_summary(set: &ImageSet) -> String {
    set.classes
        .names()
        .iter()
        .zip(set.class_counts())
        .map(|(n, c)| format!("{n} {c}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn train(c: TrainCmd, bars: &Bars) -> Result<()> {
    let params = train_params(&c.model);
    let set = restrict(ImageSet::training_folder(&c.data)?, &c.classes)?;
    let (set, held_out) = match c.holdout {
        Some(f) => {
            let s = set.split(f, None, c.model.seed)?;
            (s.train, Some(s.test))
        }
        None => (set, None),
    };
    let model = Model::train_set(&params, &set, bars)?;
    model_file::save(&model, &c.out)?;
    bars.finish();
    println!(
        "trained on {} images ({}); {} sub-windows x {} codewords; wrote {}",
        set.items.len(),
        class_summary(&set),
        params.centrist.windows(),
        params.kmeans.k,
        c.out.display()
    );
    if let Some(test) = held_out {
        let confusion = evaluate_images(&model, &test, bars)?;
        bars.finish();
        println!("held-out images ({}):", test.items.len());
        print!("{}", confusion.report().table());
    }
    Ok(())
}

fn eval(c: EvalCmd, bars: &Bars) -> Result<()> {
    if let Some(protocol) = c.protocol {
        let data = c
            .data
            .as_ref()
            .ok_or_else(|| usage("--protocol needs --data"))?;
        let params = train_params(&c.train);
        return match protocol {
            ProtocolArg::LeaveOneGroupOut => {
                let mut groups = ImageSet::groups(data)?;
                if let Some(names) = &c.classes.classes {
                    for g in &mut groups {
                        g.1 = g.1.restrict(names)?;
                    }
                }
                let report = leave_one_group_out(&params, &groups, bars)?;
                bars.finish();
                println!(
                    "leave one group out over {} groups (accuracy in %, category x group):",
                    groups.len()
                );
                print!("{}", report.table());
                if let Some(j) = &c.json {
                    write_json(j, &report)?;
                }
                Ok(())
            }
            ProtocolArg::TrainTest => {
                let split = match ImageSet::presplit(data)? {
                    Some(s) => s,
                    None => {
                        ImageSet::from_class_folders(data)?.split(c.holdout, None, c.train.seed)?
                    }
                };
                let train = restrict(split.train, &c.classes)?;
                let test = restrict(split.test, &c.classes)?;
                let model = Model::train_set(&params, &train, bars)?;
                let confusion = evaluate_images(&model, &test, bars)?;
                bars.finish();
                println!(
                    "trained on {} images, tested on {} ({} classes):",
                    train.items.len(),
                    test.items.len(),
                    train.classes.len()
                );
                print_report(&confusion.report(), c.confusion, c.json.as_deref())
            }
        };
    }
    let model_path = c
        .model
        .as_ref()
        .ok_or_else(|| usage("eval needs --model (or --protocol to train per fold)"))?;
    let mut model = model_file::load(model_path)?;
    apply_filter_options(&mut model, c.train.no_filter, c.train.p_stay)?;
    if !c.sequence.is_empty() {
        return eval_sequences(&model, &c, bars);
    }
    let data = c
        .data
        .as_ref()
        .ok_or_else(|| usage("eval needs --data or --sequence"))?;
    let test = restrict(ImageSet::test_folder(data)?, &c.classes)?;
    let confusion = evaluate_images(&model, &test, bars)?;
    bars.finish();
    println!("{} test images:", test.items.len());
    print_report(&confusion.report(), c.confusion, c.json.as_deref())
}

fn eval_sequences(model: &Model, c: &EvalCmd, bars: &Bars) -> Result<()> {
    let scored = c.classes.classes.as_deref();
    let mut filtered = Vec::new();
    let mut unfiltered = Vec::new();
    for (i, seq_path) in c.sequence.iter().enumerate() {
        let seq = Sequence::read(seq_path)?;
        let run = run_sequence(model, &seq, scored, bars)?;
        bars.finish();
        if let Some(p) = &c.plot {
            let p = if c.sequence.len() > 1 {
                numbered(p, i + 1)
            } else {
                p.clone()
            };
            let title = format!("{}: ground truth and predictions", seq_path.display());
            timeline(
                &p,
                model.classes().names(),
                &tracks(Some(&run.truth), &run.outputs),
                &title,
            )?;
        }
        let stem = seq_path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let name = if filtered.iter().any(|(n, _)| *n == stem) {
            format!("{stem}-{}", i + 1)
        } else {
            stem
        };
        filtered.push((name.clone(), run.filtered));
        unfiltered.push((name, run.unfiltered));
    }
    if let ([(name, f)], [(_, u)]) = (filtered.as_slice(), unfiltered.as_slice()) {
        let (f, u) = (f.report(), u.report());
        println!("{name}: {} scored frames", f.frames);
        println!("without the filter:");
        print!("{}", u.table());
        println!("with the filter:");
        print!("{}", f.table());
        if c.confusion {
            print!("{}", f.confusion_table());
        }
        if let Some(j) = &c.json {
            write_json(
                j,
                &SequenceReport {
                    filtered: &f,
                    unfiltered: &u,
                },
            )?;
        }
        return Ok(());
    }
    let (f, u) = (aggregate_groups(&filtered)?, aggregate_groups(&unfiltered)?);
    println!(
        "{} sequences; accuracy in %, category x sequence",
        c.sequence.len()
    );
    println!("without the filter:");
    print!("{}", u.table());
    println!("with the filter:");
    print!("{}", f.table());
    if let Some(j) = &c.json {
        write_json(j, &serde_json::json!({ "filtered": f, "unfiltered": u }))?;
    }
    Ok(())
}

/// `dir/name.png` -> `dir/name-3.png`.
fn numbered(p: &Path, k: usize) -> PathBuf {
    let stem = p
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = p
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    p.with_file_name(format!("{stem}-{k}{ext}"))
}

fn print_report(
    r: &placekit::eval::metrics::Report,
    confusion: bool,
    json: Option<&Path>,
) -> Result<()> {
    print!("{}", r.table());
    if confusion {
        print!("{}", r.confusion_table());
    }
    if let Some(j) = json {
        write_json(j, r)?;
    }
    Ok(())
}

fn tracks(truth: Option<&[Option<usize>]>, outputs: &[placekit::FrameOutput]) -> Vec<Track> {
    let mut t = Vec::new();
    if let Some(truth) = truth {
        t.push(Track {
            name: "ground truth".into(),
            labels: truth.to_vec(),
        });
    }
    t.push(Track {
        name: "filtered".into(),
        labels: outputs.iter().map(|o| Some(o.filtered)).collect(),
    });
    t.push(Track {
        name: "unfiltered".into(),
        labels: outputs.iter().map(|o| Some(o.predicted)).collect(),
    });
    t
}

fn apply_filter_options(model: &mut Model, no_filter: bool, p_stay: Option<f64>) -> Result<()> {
    if no_filter {
        model.set_temporal(TemporalModel::None)?;
    } else if let Some(p) = p_stay {
        model.set_temporal(TemporalModel::BayesFilter(BayesFilterParams { p_stay: p }))?;
    }
    Ok(())
}

fn frames_from_inputs(inputs: &[PathBuf]) -> Result<Sequence> {
    let mut frames = Vec::new();
    for p in inputs {
        let files = if p.is_dir() {
            list_images(p)?
        } else if p.is_file() || !p.exists() {
            vec![p.clone()]
        } else {
            return Err(usage(format!("{}: not a file or folder", p.display())));
        };
        frames.extend(files.into_iter().map(|path| Frame {
            path: Some(path),
            label: None,
            segment: 0,
            time: None,
        }));
    }
    Ok(Sequence { frames })
}

fn classify(c: ClassifyCmd, bars: &Bars) -> Result<()> {
    let mut model = model_file::load(&c.model)?;
    apply_filter_options(&mut model, c.no_filter, c.p_stay)?;
    let sources = [!c.inputs.is_empty(), c.sequence.is_some(), c.list.is_some()];
    if sources.iter().filter(|&&s| s).count() != 1 {
        return Err(usage("give exactly one of: image files/folders, --sequence FILE, --list FILE (or `-` for stdin)"));
    }
    let stdout = std::io::stdout();
    let mut writer = FrameWriter::new(
        std::io::BufWriter::new(stdout.lock()),
        c.format,
        model.classes().clone(),
    )?;
    if c.list.as_deref() == Some(Path::new("-")) {
        return classify_stdin(&model, &mut writer, c.plot.as_deref());
    }
    let seq = if let Some(s) = &c.sequence {
        Sequence::read(s)?
    } else if let Some(l) = &c.list {
        let text = std::fs::read_to_string(l)
            .with_context(|| format!("{}: cannot read the list", l.display()))?;
        let base = l.parent().unwrap_or(Path::new("."));
        let paths: Vec<PathBuf> = text
            .lines()
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .map(|s| base.join(s))
            .collect();
        frames_from_inputs(&paths)?
    } else {
        frames_from_inputs(&c.inputs)?
    };
    if seq.is_empty() {
        return Err(usage("no images to classify"));
    }
    let run = run_sequence(&model, &seq, None, bars)?;
    bars.finish();
    for (i, (f, o)) in seq.frames.iter().zip(&run.outputs).enumerate() {
        writer.write(
            i,
            f.path.as_deref().unwrap_or(Path::new("")),
            f.label.as_deref(),
            o,
        )?;
    }
    writer.flush()?;
    if let Some(p) = &c.plot {
        let labelled = seq.frames.iter().any(|f| f.label.is_some());
        let t = tracks(labelled.then_some(run.truth.as_slice()), &run.outputs);
        timeline(p, model.classes().names(), &t, "placekit classify")?;
    }
    Ok(())
}

/// Frame by frame from stdin, printing each answer as soon as it is known.
fn classify_stdin<W: Write>(
    model: &Model,
    writer: &mut FrameWriter<W>,
    plot: Option<&Path>,
) -> Result<()> {
    let mut stream = model.stream()?;
    let mut outputs = Vec::new();
    for (i, line) in std::io::stdin().lock().lines().enumerate() {
        let line = line.context("reading stdin")?;
        let p = line.trim();
        if p.is_empty() {
            continue;
        }
        let path = Path::new(p);
        let img = model.image_loader().load_gray(path)?;
        let o = stream
            .push(&img)
            .with_context(|| format!("{}", path.display()))?;
        writer.write(i, path, None, &o)?;
        writer.flush()?;
        if plot.is_some() {
            outputs.push(o);
        }
    }
    if let Some(p) = plot {
        timeline(
            p,
            model.classes().names(),
            &tracks(None, &outputs),
            "placekit classify",
        )?;
    }
    Ok(())
}

fn describe(c: DescribeCmd) -> Result<()> {
    let model = c.model.as_deref().map(model_file::load).transpose()?;
    let (loader, mut extractor) = match &model {
        Some(m) => (m.image_loader().clone(), m.extractor()?),
        None => (
            ImageLoader::default(),
            CentristExtractor::new(CentristParams {
                sobel: !c.no_sobel,
                grid: c.grid,
                drop_extremes: c.drop_extremes,
            })?,
        ),
    };
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    for path in &c.images {
        let img = loader.load_gray(path)?;
        let d = extractor
            .describe(&img)
            .with_context(|| format!("{}", path.display()))?;
        let codewords = model.as_ref().map(|m| m.encode(&d)).transpose()?;
        let values: &[f32] = if c.global { d.global() } else { d.as_slice() };
        match c.format {
            VectorFormat::Json => {
                let v = serde_json::json!({
                    "path": path.to_string_lossy(),
                    "width": img.width(),
                    "height": img.height(),
                    "windows": if c.global { 1 } else { d.windows() },
                    "bins": d.bins(),
                    "values": values,
                    "codewords": codewords,
                });
                serde_json::to_writer(&mut out, &v)?;
                writeln!(out)?;
            }
            VectorFormat::Csv => {
                write!(out, "{}", path.display())?;
                for v in values {
                    write!(out, ",{v}")?;
                }
                writeln!(out)?;
            }
        }
    }
    out.flush()?;
    Ok(())
}

fn describe_model(c: DescribeModelCmd) -> Result<()> {
    let m = model_file::load(&c.model)?;
    let size = std::fs::metadata(&c.model).map(|m| m.len()).unwrap_or(0);
    println!(
        "model file      {} ({} bytes, format version {})",
        c.model.display(),
        size,
        model_file::FORMAT_VERSION
    );
    let p = m.provenance();
    println!("trained by      placekit {}", p.placekit_version);
    println!("classes         {}", m.classes().names().join(", "));
    println!(
        "training images {}",
        m.classes()
            .names()
            .iter()
            .zip(&p.images_per_class)
            .map(|(n, c)| format!("{n} {c}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let placekit::Descriptor::SpatialCentrist(d) = m.descriptor();
    println!(
        "descriptor      spatial CENTRIST: {}x{} sub-windows, {} bins, census of the {} image",
        d.grid,
        d.grid,
        d.bins(),
        if d.sobel {
            "Sobel gradient"
        } else {
            "intensity"
        }
    );
    let placekit::Quantizer::PerWindowKMeans(cb) = m.quantizer();
    let iters: Vec<usize> = cb.iter().map(|k| k.iterations).collect();
    println!(
        "codebooks       k-means++ per sub-window: K = {} (seed {}), Lloyd iterations {}..{}",
        p.kmeans.k,
        p.kmeans.seed,
        iters.iter().min().unwrap_or(&0),
        iters.iter().max().unwrap_or(&0)
    );
    println!(
        "classifier      naive Bayes over codewords, alpha = {}, {:?} prior",
        p.naive_bayes.alpha, p.naive_bayes.prior
    );
    match m.temporal() {
        TemporalModel::None => println!("temporal        none"),
        TemporalModel::BayesFilter(f) => {
            println!("temporal        Bayesian filter, p_stay = {}", f.p_stay)
        }
    }
    let l = m.image_loader();
    println!(
        "images          {}, at most {} pixels",
        l.width
            .map(|w| format!("resized to width {w}"))
            .unwrap_or_else(|| "full size".into()),
        l.max_pixels
    );
    Ok(())
}

fn make_tour(c: MakeTourCmd) -> Result<()> {
    let timeline = Sequence::read(&c.labels)?;
    let dir =
        std::fs::canonicalize(&c.images).with_context(|| format!("{}", c.images.display()))?;
    let images = ImageSet::from_class_folders(&dir)?;
    let map = c
        .map
        .iter()
        .map(|m| {
            m.split_once('=')
                .map(|(a, b)| (a.to_string(), b.to_string()))
                .ok_or_else(|| usage(format!("--map `{m}`: expected LABEL=CLASS")))
        })
        .collect::<Result<Vec<_>>>()?;
    let params = TourParams {
        seed: c.seed,
        dwell: c.dwell,
        map,
        filler: c.filler.clone(),
    };
    let tour = build_tour(&timeline, &images, &params)?;
    placekit::core::fsio::write_atomic(&c.out, tour.to_csv()?.as_bytes())?;
    let scored = tour
        .frames
        .iter()
        .filter(|f| {
            f.label
                .as_deref()
                .is_some_and(|l| images.classes.index_of(l).is_some())
        })
        .count();
    println!(
        "wrote {} ({} frames, {} with an image class label)",
        c.out.display(),
        tour.len(),
        scored
    );
    Ok(())
}

fn demo(c: DemoCmd, bars: &Bars) -> Result<()> {
    let params = placekit::demo::DemoParams {
        seed: c.seed,
        ..Default::default()
    };
    if let Some(out) = &c.out {
        std::fs::create_dir_all(out).with_context(|| format!("{}", out.display()))?;
    }
    let r = placekit::demo::run(&params, c.out.as_deref(), bars)?;
    bars.finish();
    println!(
        "placekit demo: a SYNTHETIC world of {} procedurally drawn room types.",
        r.model.classes().len()
    );
    println!(
        "Trained the VPC pipeline (spatial CENTRIST, k-means++ K = {} per sub-window, naive Bayes) on {} images,",
        params.k,
        params.train_per_class * r.model.classes().len()
    );
    println!(
        "then toured {} frames ({}% non-characteristic wall views, unlabelled transitions).\n",
        r.tour_frames,
        (params.uninformative * 100.0).round()
    );
    println!("per frame, without the Bayesian filter:");
    print!("{}", r.unfiltered.table());
    println!("\nwith the Bayesian filter (p_stay = 0.99):");
    print!("{}", r.filtered.table());
    println!("\nThese images are drawings, not photographs; accuracy on real data is in docs/experiments.md.");
    match &c.out {
        Some(out) => {
            println!("Files written to {}. Try:", out.display());
            println!("  placekit eval --model {0}/model.placekit --sequence {0}/tour.csv --plot {0}/tour.png", out.display());
            println!(
                "  placekit train --data {0}/train --out {0}/again.placekit --k 16",
                out.display()
            );
        }
        None => println!(
            "Run `placekit demo --out DIR` to write the images, tour, model and timeline plot."
        ),
    }
    Ok(())
}
