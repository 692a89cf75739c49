//! Multi-modal tours (issue 27, item 1): the timeline of a laser tour (a simulated walk
//! through a floor plan, one scan per pose, labelled with the pose's room) seen by a camera as
//! well, at the camera's own rate.
//!
//! - **The camera's timeline** ([`camera_timeline`]): frames at `rate_hz` from each segment's
//!   first scan to its last, each labelled with the room of the latest scan at or before it
//!   (the robot is where its last scan put it), time-stamped.
//! - **Its photographs**: the timeline filled by [`super::tour::build_tour`] (a room category
//!   mapped to an image class by name or by an explicit map, e.g. `corridor=entrance_hall`;
//!   each photograph held for `dwell` frames, so that successive views are correlated).
//! - **Uninformative frames** ([`CameraParams::uninformative`]): a share of the held views
//!   replaced, for their whole dwell, by what a robot's camera often sees instead of a room: a
//!   blur of the view (motion, focus) or a close-up filling the frame (a wall, a door) cut from
//!   a small patch of it, written as PNG files. Their label stays the room's: they are
//!   scored, and hard.
//!
//! Everything is drawn from seeded generators: the same tour, images and parameters give the
//! same files.

use std::path::{Path, PathBuf};

use placekit_core::{Error, Result, SplitMix64};

use super::folder::ImageSet;
use super::sequence::{Frame, Sequence};
use super::tour::{build_tour, TourParams};

/// How the camera sees a tour.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraParams {
    /// Frames per second. By default, 5 (half the laser's 10 Hz).
    pub rate_hz: f64,
    /// The photographs: seed, dwell (in camera frames; by default 5, one second at 5 Hz),
    /// label map and filler classes.
    pub tour: TourParams,
    /// The share of held views replaced by an uninformative frame, in [0, 1]. By default, 0.
    pub uninformative: f64,
}

impl Default for CameraParams {
    fn default() -> Self {
        CameraParams {
            rate_hz: 5.0,
            tour: TourParams {
                dwell: 5,
                ..TourParams::default()
            },
            uninformative: 0.0,
        }
    }
}

impl CameraParams {
    /// Checks the rate and the share.
    pub fn check(&self) -> Result<()> {
        if !(self.rate_hz.is_finite() && self.rate_hz > 0.0 && self.rate_hz <= 1000.0) {
            return Err(Error::param(
                "camera-hz",
                format!("{}: frames per second in (0, 1000]", self.rate_hz),
            ));
        }
        if !(0.0..=1.0).contains(&self.uninformative) {
            return Err(Error::param(
                "uninformative",
                format!("{}: a share in [0, 1]", self.uninformative),
            ));
        }
        Ok(())
    }
}

/// The camera's frames over a timed timeline of scans: per segment, one frame every
/// `1 / rate_hz` seconds from its first scan's time to its last, labelled as the latest scan
/// at or before it. Every scan needs a time stamp, rising within its segment.
pub fn camera_timeline(scans: &Sequence, rate_hz: f64) -> Result<Sequence> {
    CameraParams {
        rate_hz,
        ..CameraParams::default()
    }
    .check()?;
    let mut frames = Vec::new();
    for range in scans.segments() {
        let start = range.start;
        let segment = scans.frames[start].segment;
        let part = &scans.frames[range];
        let time = |i: usize| {
            part[i]
                .time
                .ok_or_else(|| Error::InvalidData(format!("scan {} has no time stamp", start + i)))
        };
        let (t0, t1) = (time(0)?, time(part.len() - 1)?);
        let mut at = 0;
        for k in 0.. {
            let t = t0 + k as f64 / rate_hz;
            if t > t1 + 1e-9 {
                break;
            }
            while at + 1 < part.len() && time(at + 1)? <= t + 1e-9 {
                at += 1;
            }
            if at > 0 && time(at)? < time(at - 1)? {
                return Err(Error::InvalidData(format!(
                    "scan {}: time goes backwards",
                    start + at
                )));
            }
            frames.push(Frame {
                path: None,
                label: part[at].label.clone(),
                segment,
                time: Some(t),
            });
        }
    }
    Ok(Sequence { frames })
}

/// What an uninformative frame shows instead of its view.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Degradation {
    /// The view blurred (a Gaussian of a twelfth of the image's shorter side).
    Blur,
    /// A patch of the view (a sixth of each side, at a random place) enlarged to fill the
    /// frame: a close-up of a wall, a cupboard, a door.
    CloseUp,
}

impl Degradation {
    /// The name used in file names.
    pub fn name(self) -> &'static str {
        match self {
            Degradation::Blur => "blur",
            Degradation::CloseUp => "closeup",
        }
    }
}

/// Writes `kind` of the image `src` to `out` (PNG), drawing the close-up's place with `seed`.
pub fn degrade(src: &Path, kind: Degradation, seed: u64, out: &Path) -> Result<()> {
    let img = image::open(src)
        .map_err(|e| Error::dataset(src, None, format!("cannot decode: {e}")))?
        .to_rgb8();
    let (w, h) = img.dimensions();
    if w < 6 || h < 6 {
        return Err(Error::dataset(
            src,
            None,
            "too small to degrade (under 6 pixels)",
        ));
    }
    let result = match kind {
        Degradation::Blur => image::imageops::blur(&img, w.min(h) as f32 / 12.0),
        Degradation::CloseUp => {
            let (cw, ch) = (w / 6, h / 6);
            let mut rng = SplitMix64::new(seed);
            let (x, y) = (
                rng.below((w - cw) as usize) as u32,
                rng.below((h - ch) as usize) as u32,
            );
            let patch = image::imageops::crop_imm(&img, x, y, cw, ch).to_image();
            image::imageops::resize(&patch, w, h, image::imageops::FilterType::Triangle)
        }
    };
    let mut bytes = Vec::new();
    result
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .map_err(|e| Error::InvalidData(format!("{}: cannot encode: {e}", out.display())))?;
    placekit_core::fsio::write_atomic(out, &bytes)
}

/// A multi-modal tour's camera track: [`camera_timeline`] over `scans`, filled with
/// photographs of `images` ([`build_tour`]), a share of its held views made uninformative,
/// their images written into the folder `uninformative_dir` (created if need be; the
/// result's paths to them are that folder's).
pub fn camera_track(
    scans: &Sequence,
    images: &ImageSet,
    params: &CameraParams,
    uninformative_dir: &Path,
) -> Result<Sequence> {
    params.check()?;
    let timeline = camera_timeline(scans, params.rate_hz)?;
    let mut track = build_tour(&timeline, images, &params.tour)?;
    if params.uninformative == 0.0 {
        return Ok(track);
    }
    let dir = uninformative_dir;
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let mut rng = SplitMix64::new(params.tour.seed ^ 0x756e_696e_666f);
    let mut start = 0;
    let mut made = 0usize;
    while start < track.len() {
        let same = |f: &Frame| {
            f.path == track.frames[start].path && f.segment == track.frames[start].segment
        };
        let end = (start..track.len())
            .find(|&i| !same(&track.frames[i]))
            .unwrap_or(track.len());
        if rng.uniform(0.0, 1.0) < params.uninformative {
            let kind = if rng.below(2) == 0 {
                Degradation::Blur
            } else {
                Degradation::CloseUp
            };
            let src = track.frames[start].path.clone().unwrap_or_default();
            let stem = src.file_stem().and_then(|s| s.to_str()).unwrap_or("frame");
            let out: PathBuf = dir.join(format!("{made:06}-{stem}-{}.png", kind.name()));
            degrade(&src, kind, rng.next_u64(), &out)?;
            for f in &mut track.frames[start..end] {
                f.path = Some(out.clone());
            }
            made += 1;
        }
        start = end;
    }
    Ok(track)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scans(times: &[(f64, &str, u32)]) -> Sequence {
        Sequence {
            frames: times
                .iter()
                .map(|&(t, l, s)| Frame {
                    path: None,
                    label: Some(l.into()),
                    segment: s,
                    time: Some(t),
                })
                .collect(),
        }
    }

    #[test]
    fn the_camera_sees_the_room_of_the_latest_scan_at_its_own_rate() {
        let s = scans(&[
            (0.0, "a", 0),
            (0.1, "a", 0),
            (0.2, "b", 0),
            (0.3, "b", 0),
            (0.4, "c", 0),
            (5.0, "d", 1),
            (5.25, "e", 1),
        ]);
        let cam = camera_timeline(&s, 5.0).unwrap();
        let got: Vec<(f64, &str, u32)> = cam
            .frames
            .iter()
            .map(|f| (f.time.unwrap(), f.label.as_deref().unwrap(), f.segment))
            .collect();
        assert_eq!(
            got,
            vec![
                (0.0, "a", 0),
                (0.2, "b", 0),
                (0.4, "c", 0),
                (5.0, "d", 1),
                (5.2, "d", 1)
            ]
        );
        let mut untimed = s.clone();
        untimed.frames[2].time = None;
        assert!(camera_timeline(&untimed, 5.0).is_err());
        assert!(camera_timeline(&s, 0.0).is_err());
        assert!(camera_timeline(&s, f64::NAN).is_err());
    }

    #[test]
    fn degraded_views_lose_their_detail() {
        let dir = tempfile::tempdir().unwrap();
        let src = dir.path().join("v.png");
        let img = image::RgbImage::from_fn(120, 90, |x, y| {
            let v = if (x / 3 + y / 3) % 2 == 0 { 250 } else { 5 };
            image::Rgb([v, v, v])
        });
        img.save(&src).unwrap();
        let energy = |p: &Path| {
            let g = image::open(p).unwrap().to_luma8();
            let (w, h) = g.dimensions();
            let mut e = 0.0;
            for y in 0..h {
                for x in 1..w {
                    e += (g.get_pixel(x, y)[0] as f64 - g.get_pixel(x - 1, y)[0] as f64).abs();
                }
            }
            e / (w * h) as f64
        };
        let base = energy(&src);
        for kind in [Degradation::Blur, Degradation::CloseUp] {
            let out = dir.path().join(format!("{}.png", kind.name()));
            degrade(&src, kind, 7, &out).unwrap();
            let d = image::open(&out).unwrap();
            assert_eq!((d.width(), d.height()), (120, 90));
            let e = energy(&out);
            assert!(e < base / 3.0, "{kind:?}: {e} against {base}");
        }
        let bad = dir.path().join("bad.png");
        std::fs::write(&bad, b"not an image").unwrap();
        let e = degrade(&bad, Degradation::Blur, 0, &dir.path().join("o.png")).unwrap_err();
        assert!(e.to_string().contains("bad.png"), "{e}");
    }

    #[test]
    fn a_track_holds_its_views_and_replaces_a_share_of_them_for_their_whole_dwell() {
        let dir = tempfile::tempdir().unwrap();
        for class in ["bedroom", "kitchen"] {
            std::fs::create_dir_all(dir.path().join(class)).unwrap();
            for k in 0..3 {
                image::RgbImage::from_fn(24, 24, |x, y| {
                    image::Rgb([(x * 9) as u8, (y * 7) as u8, k])
                })
                .save(dir.path().join(class).join(format!("{k}.png")))
                .unwrap();
            }
        }
        let images = ImageSet::from_class_folders(dir.path()).unwrap();
        let timeline: Vec<(f64, &str, u32)> = (0..200)
            .map(|i| {
                (
                    i as f64 * 0.1,
                    if i < 100 { "bedroom" } else { "kitchen" },
                    0,
                )
            })
            .collect();
        let out = dir.path().join("out");
        let params = CameraParams {
            uninformative: 0.5,
            ..CameraParams::default()
        };
        let track = camera_track(&scans(&timeline), &images, &params, &out).unwrap();
        assert_eq!(track.len(), 100);
        assert_eq!(track.frames[60].label.as_deref(), Some("kitchen"));
        let degraded = |f: &Frame| f.path.as_ref().unwrap().starts_with(&out);
        let n = track.frames.iter().filter(|f| degraded(f)).count();
        assert!((20..=80).contains(&n), "{n} of 100 uninformative");
        for block in track.frames.chunks(5) {
            assert!(
                block.iter().all(|f| f.path == block[0].path),
                "a view is held for its dwell"
            );
        }
        let again = camera_track(&scans(&timeline), &images, &params, &out).unwrap();
        assert_eq!(again, track);
        let none =
            camera_track(&scans(&timeline), &images, &CameraParams::default(), &out).unwrap();
        assert!(none.frames.iter().all(|f| !degraded(f)));
    }
}
