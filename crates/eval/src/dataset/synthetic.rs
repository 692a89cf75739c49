//! A synthetic world of room types, for the demo and for end-to-end tests that must run
//! without `../shared/data`.
//!
//! Each room type is drawn procedurally with structure of its own, so that CENTRIST (which
//! sees local edge patterns in each sub-window) can tell them apart:
//!
//! - `corridor`: lines converging to a vanishing point, door frames on the side walls;
//! - `office`: shelves of vertical book spines in the upper half, a desk and a monitor;
//! - `kitchen`: a band of small backsplash tiles between wall and base cabinets;
//! - `bedroom`: a large soft bed with pillows, smooth walls, few edges.
//!
//! Every image varies (viewpoint, scale, brightness, noise), and [`SyntheticWorld::tour`]
//! mixes in non-characteristic views (a close-up of a textured wall, the same for every
//! room), as a robot's camera sees them: single frames are then often ambiguous, and the
//! temporal filter has something to do. None of this is real data: real accuracy figures
//! come from the experiments in `docs/experiments.md`.

use placekit_core::{ClassSet, GrayImage, Result, SplitMix64};

/// Image width of the synthetic world.
pub const WIDTH: usize = 128;
/// Image height of the synthetic world.
pub const HEIGHT: usize = 96;

/// The room types, in class order.
pub const ROOMS: &[&str] = &["bedroom", "corridor", "kitchen", "office"];

/// A deterministic generator of room images and tours.
#[derive(Clone, Debug)]
pub struct SyntheticWorld {
    seed: u64,
}

struct Canvas {
    px: Vec<f32>,
}

impl Canvas {
    fn new(v: f32) -> Self {
        Canvas {
            px: vec![v; WIDTH * HEIGHT],
        }
    }
    fn rect(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, v: f32) {
        let (xa, xb) = (
            x0.max(0.0) as usize,
            (x1.min(WIDTH as f32)).max(0.0) as usize,
        );
        let (ya, yb) = (
            y0.max(0.0) as usize,
            (y1.min(HEIGHT as f32)).max(0.0) as usize,
        );
        for y in ya..yb {
            for x in xa..xb {
                self.px[y * WIDTH + x] = v;
            }
        }
    }
    fn line(&mut self, (x0, y0): (f32, f32), (x1, y1): (f32, f32), v: f32) {
        let steps = ((x1 - x0).abs().max((y1 - y0).abs()) as usize).max(1);
        for s in 0..=steps {
            let t = s as f32 / steps as f32;
            let (x, y) = (x0 + (x1 - x0) * t, y0 + (y1 - y0) * t);
            if x >= 0.0 && y >= 0.0 && (x as usize) < WIDTH && (y as usize) < HEIGHT {
                self.px[y as usize * WIDTH + x as usize] = v;
            }
        }
    }
    fn ellipse(&mut self, cx: f32, cy: f32, rx: f32, ry: f32, v: f32) {
        for y in 0..HEIGHT {
            for x in 0..WIDTH {
                let (dx, dy) = ((x as f32 - cx) / rx, (y as f32 - cy) / ry);
                if dx * dx + dy * dy <= 1.0 {
                    self.px[y * WIDTH + x] = v;
                }
            }
        }
    }
    fn finish(
        mut self,
        rng: &mut SplitMix64,
        gain: f32,
        offset: f32,
        noise: f32,
    ) -> Result<GrayImage> {
        for p in &mut self.px {
            *p = *p * gain + offset + (rng.next_f64() as f32 - 0.5) * noise;
        }
        GrayImage::new(
            WIDTH,
            HEIGHT,
            self.px.iter().map(|&p| p.clamp(0.0, 255.0) as u8).collect(),
        )
    }
}

impl SyntheticWorld {
    /// A world whose images are all determined by `seed`.
    pub fn new(seed: u64) -> Self {
        SyntheticWorld { seed }
    }

    /// The room types.
    pub fn classes(&self) -> ClassSet {
        // ROOMS is a fixed list of distinct names.
        ClassSet::new(ROOMS.iter().map(|s| s.to_string()).collect())
            .unwrap_or_else(|_| unreachable!())
    }

    /// Image number `index` of room type `class` (0..4), characteristic view.
    pub fn image(&self, class: usize, index: u64) -> Result<GrayImage> {
        let mut rng = SplitMix64::derive(self.seed, (class as u64) << 40 | index);
        let mut u = |lo: f32, hi: f32| lo + (hi - lo) * rng.next_f64() as f32;
        let (w, h) = (WIDTH as f32, HEIGHT as f32);
        let mut c;
        match class % ROOMS.len() {
            0 => {
                // bedroom: smooth wall, big bed, pillows, a headboard
                c = Canvas::new(u(150.0, 190.0));
                let top = u(0.45, 0.6) * h;
                let (x0, x1) = (u(0.05, 0.25) * w, u(0.75, 0.95) * w);
                c.rect(x0, top - 0.15 * h, x1, top, u(90.0, 120.0));
                c.rect(x0, top, x1, h, u(200.0, 235.0));
                let py = top + 0.08 * h;
                c.ellipse(x0 + 0.2 * (x1 - x0), py, 0.12 * w, 0.06 * h, 245.0);
                c.ellipse(x0 + 0.7 * (x1 - x0), py, 0.12 * w, 0.06 * h, 245.0);
            }
            1 => {
                // corridor: vanishing point, converging edges, door frames
                c = Canvas::new(u(120.0, 150.0));
                let (vx, vy) = (u(0.35, 0.65) * w, u(0.35, 0.55) * h);
                let (ew, eh) = (u(0.08, 0.16) * w, u(0.1, 0.2) * h);
                c.rect(vx - ew, vy - eh, vx + ew, vy + eh, u(40.0, 70.0));
                for &(cx, cy) in &[(0.0, 0.0), (w, 0.0), (0.0, h), (w, h)] {
                    let ex = if cx == 0.0 { vx - ew } else { vx + ew };
                    let ey = if cy == 0.0 { vy - eh } else { vy + eh };
                    c.line((cx, cy), (ex, ey), 30.0);
                }
                let mut t = u(0.1, 0.25);
                while t < 0.85 {
                    for side in [0.0f32, 1.0] {
                        let x = if side == 0.0 {
                            t * (vx - ew)
                        } else {
                            w - t * (w - vx - ew)
                        };
                        let y0 = t * (vy - eh);
                        let y1 = h - t * (h - vy - eh);
                        c.line((x, y0), (x, y1), 60.0);
                    }
                    t += u(0.15, 0.3);
                }
            }
            2 => {
                // kitchen: upper cabinets, tile band, base cabinets
                c = Canvas::new(u(170.0, 210.0));
                let band0 = u(0.35, 0.45) * h;
                let band1 = band0 + u(0.15, 0.25) * h;
                let tile = u(4.0, 7.0);
                let mut y = band0;
                while y < band1 {
                    let mut x = 0.0;
                    while x < w {
                        c.rect(x + 1.0, y + 1.0, x + tile, y + tile, u(200.0, 240.0));
                        x += tile;
                    }
                    y += tile;
                }
                let door = u(14.0, 22.0);
                let mut x = u(0.0, door);
                while x < w {
                    c.rect(x + 1.0, band1 + 2.0, x + door - 1.0, h, u(90.0, 130.0));
                    c.rect(x + 1.0, 0.0, x + door - 1.0, band0 - 3.0, u(90.0, 130.0));
                    x += door;
                }
            }
            _ => {
                // office: book shelves, desk, monitor
                c = Canvas::new(u(140.0, 180.0));
                let shelf = u(0.18, 0.26) * h;
                let mut y = u(0.0, 0.05) * h;
                for _ in 0..2 {
                    let mut x = 0.0;
                    while x < w {
                        let bw = u(2.0, 4.0);
                        c.rect(
                            x,
                            y + u(0.0, 0.3) * shelf,
                            x + bw,
                            y + shelf,
                            u(30.0, 220.0),
                        );
                        x += bw + u(0.0, 1.5);
                    }
                    c.rect(0.0, y + shelf, w, y + shelf + 2.0, 60.0);
                    y += shelf + 3.0;
                }
                let desk = u(0.7, 0.8) * h;
                c.rect(0.0, desk, w, desk + 4.0, 70.0);
                let mx = u(0.3, 0.6) * w;
                c.rect(mx, desk - 0.22 * h, mx + 0.25 * w, desk - 2.0, 20.0);
            }
        }
        let (gain, offset, noise) = (u(0.7, 1.15), u(-25.0, 25.0), u(4.0, 12.0));
        c.finish(&mut rng, gain, offset, noise)
    }

    /// A non-characteristic view (textured wall close-up), the same kind for every room.
    pub fn uninformative(&self, index: u64) -> Result<GrayImage> {
        let mut rng = SplitMix64::derive(self.seed ^ 0x5EED, index);
        let base = 100.0 + 80.0 * rng.next_f64() as f32;
        let mut c = Canvas::new(base);
        let blobs = 3 + rng.below(5);
        for _ in 0..blobs {
            let (x, y) = (
                rng.next_f64() as f32 * WIDTH as f32,
                rng.next_f64() as f32 * HEIGHT as f32,
            );
            let r = 5.0 + 25.0 * rng.next_f64() as f32;
            c.ellipse(
                x,
                y,
                r,
                r * 0.7,
                base + 40.0 * (rng.next_f64() as f32 - 0.5),
            );
        }
        c.finish(&mut rng, 1.0, 0.0, 30.0)
    }

    /// `per_class` training images of every room, with their class. As in frames a robot
    /// records, a fraction `uninformative` of them are wall close-ups labelled with the room
    /// they were taken in: the classifier learns that such views say little.
    pub fn training_set(
        &self,
        per_class: usize,
        uninformative: f64,
    ) -> Result<Vec<(GrayImage, usize)>> {
        let mut out = Vec::with_capacity(per_class * ROOMS.len());
        let mut rng = SplitMix64::derive(self.seed, 0x7EA1);
        for class in 0..ROOMS.len() {
            for i in 0..per_class {
                let index = (class * per_class + i) as u64;
                let img = if rng.next_f64() < uninformative {
                    self.uninformative(index)?
                } else {
                    self.image(class, index)?
                };
                out.push((img, class));
            }
        }
        Ok(out)
    }

    /// A tour: `visits` room visits of 40-100 frames with 8-frame unlabelled transitions
    /// between them; `uninformative` is the fraction of frames showing a wall close-up (still
    /// labelled with the room). Frame images are drawn from indices disjoint from the training
    /// set's (offset 1 000 000).
    ///
    pub fn tour(
        &self,
        visits: usize,
        uninformative: f64,
    ) -> Result<Vec<(GrayImage, Option<usize>)>> {
        let mut rng = SplitMix64::derive(self.seed, 0x70_0E);
        let mut out = Vec::new();
        let mut room = rng.below(ROOMS.len());
        let mut index = 1_000_000u64;
        for v in 0..visits {
            if v > 0 {
                for _ in 0..8 {
                    index += 1;
                    out.push((self.uninformative(index)?, None));
                }
                room = (room + 1 + rng.below(ROOMS.len() - 1)) % ROOMS.len();
            }
            let len = 40 + rng.below(61);
            for _ in 0..len {
                index += 1;
                let img = if rng.next_f64() < uninformative {
                    self.uninformative(index)?
                } else {
                    self.image(room, index)?
                };
                out.push((img, Some(room)));
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn images_are_deterministic_and_differ_between_rooms() {
        let w = SyntheticWorld::new(1);
        assert_eq!(w.image(2, 5).unwrap(), w.image(2, 5).unwrap());
        assert_ne!(w.image(2, 5).unwrap(), w.image(2, 6).unwrap());
        assert_ne!(w.image(0, 5).unwrap(), w.image(1, 5).unwrap());
        let t = w.tour(3, 0.2).unwrap();
        let train = w.training_set(10, 0.5).unwrap();
        assert_eq!(train.len(), 40);
        assert!(t.len() >= 3 * 40 + 16);
        assert!(t.iter().any(|(_, l)| l.is_none()));
    }
}
