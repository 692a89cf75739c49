//! Bilinear resampling of grey images.
//!
//! Pixel-centre aligned, as OpenCV's `INTER_LINEAR`: the destination pixel x samples the
//! source at (x + 0.5) * scale - 0.5, clamped to the image, then linear interpolation of the
//! four neighbours, rounded to nearest. (For strong down-scaling bilinear aliases; CENTRIST
//! pipelines resize by modest factors.)

use placekit_core::{Error, GrayImage, Result, RgbImage};

/// Resizes `img` to `width` x `height` pixels.
pub fn resize_bilinear(img: &GrayImage, width: usize, height: usize) -> Result<GrayImage> {
    if width == 0 || height == 0 {
        return Err(Error::param(
            "width",
            format!("cannot resize to {width}x{height}"),
        ));
    }
    let (sw, sh) = (img.width(), img.height());
    let taps = |dst: usize, src: usize| -> Vec<(usize, usize, f32)> {
        let scale = src as f32 / dst as f32;
        (0..dst)
            .map(|d| {
                let s = ((d as f32 + 0.5) * scale - 0.5).clamp(0.0, (src - 1) as f32);
                let i0 = s.floor() as usize;
                let i1 = (i0 + 1).min(src - 1);
                (i0, i1, s - i0 as f32)
            })
            .collect()
    };
    let xs = taps(width, sw);
    let ys = taps(height, sh);
    let mut out = Vec::with_capacity(width * height);
    let mut tmp0 = vec![0f32; width];
    let mut tmp1 = vec![0f32; width];
    for &(y0, y1, fy) in &ys {
        let (r0, r1) = (img.row(y0), img.row(y1));
        for (i, &(x0, x1, fx)) in xs.iter().enumerate() {
            tmp0[i] = r0[x0] as f32 * (1.0 - fx) + r0[x1] as f32 * fx;
            tmp1[i] = r1[x0] as f32 * (1.0 - fx) + r1[x1] as f32 * fx;
        }
        out.extend(
            tmp0.iter()
                .zip(&tmp1)
                .map(|(&a, &b)| (a * (1.0 - fy) + b * fy + 0.5).clamp(0.0, 255.0) as u8),
        );
    }
    GrayImage::new(width, height, out)
}

/// Resizes `img` to `width` pixels wide, keeping the aspect ratio (height rounded, at least 1).
pub fn resize_to_width(img: &GrayImage, width: usize) -> Result<GrayImage> {
    let height =
        ((img.height() as f64 * width as f64 / img.width() as f64).round() as usize).max(1);
    resize_bilinear(img, width, height)
}

/// Resizes each channel of `img` to `width` pixels wide, keeping the aspect ratio.
pub fn resize_rgb_to_width(img: &RgbImage, width: usize) -> Result<RgbImage> {
    let height =
        ((img.height() as f64 * width as f64 / img.width() as f64).round() as usize).max(1);
    let planes: Vec<GrayImage> = (0..3)
        .map(|c| {
            GrayImage::new(img.width(), img.height(), img.channel(c))
                .and_then(|p| resize_bilinear(&p, width, height))
        })
        .collect::<Result<_>>()?;
    let data = (0..width * height)
        .flat_map(|i| {
            [
                planes[0].as_slice()[i],
                planes[1].as_slice()[i],
                planes[2].as_slice()[i],
            ]
        })
        .collect();
    RgbImage::new(width, height, data)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_image_stays_constant_and_identity_is_exact() {
        let img = GrayImage::from_fn(7, 5, |_, _| 99).unwrap();
        let r = resize_bilinear(&img, 13, 3).unwrap();
        assert!(r.as_slice().iter().all(|&v| v == 99));
        let g = GrayImage::from_fn(6, 4, |x, y| (x * 30 + y) as u8).unwrap();
        assert_eq!(resize_bilinear(&g, 6, 4).unwrap(), g);
    }

    #[test]
    fn halving_averages_pairs() {
        let g = GrayImage::new(4, 1, vec![0, 100, 200, 250]).unwrap();
        let r = resize_bilinear(&g, 2, 1).unwrap();
        assert_eq!(r.as_slice(), &[50, 225]);
    }

    #[test]
    fn width_keeps_aspect() {
        let g = GrayImage::from_fn(1280, 720, |_, _| 0).unwrap();
        let r = resize_to_width(&g, 320).unwrap();
        assert_eq!((r.width(), r.height()), (320, 180));
        assert!(resize_bilinear(&g, 0, 3).is_err());
    }
}
