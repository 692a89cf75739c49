//! Image decoding to 8-bit grey.
//!
//! Formats: JPEG, PNG, PPM/PGM (the `image` crate's decoders for PNG and PNM; JPEG through
//! zune-jpeg, the decoder `image` uses, called directly in its strict mode after a check of the
//! file's marker structure ([`crate::jpeg_markers`]), so that a truncated file or corrupt
//! entropy-coded data is an error rather than grey or garbage pixels, and a
//! header whose size the file's bytes cannot hold is refused before the pixels are allocated).
//! Colour is converted with the ITU-R BT.601 luma weights 0.299 R + 0.587 G + 0.114 B using
//! OpenCV's fixed-point rounding (`cvtColor(..., COLOR_RGB2GRAY)` on 8-bit input: weights
//! 4899, 9617, 1868 over 2^14, plus half), so grey values match OpenCV pipelines bit for bit.
//! The image's dimensions are read from its header and checked against a pixel limit
//! (default 100 Mpixel) before any pixel buffer is allocated. [`ImageLoader::load`] decodes
//! once for readers that need both grey and colour (a combination of descriptors).

use std::io::Cursor;
use std::path::Path;

use image::{DynamicImage, ImageReader};
use placekit_core::{Error, GrayImage, Result, RgbImage};

use crate::resize::resize_to_width;

/// Default pixel limit: 100 Mpixel.
pub const DEFAULT_MAX_PIXELS: u64 = 100_000_000;

/// BT.601 weights in OpenCV's 14-bit fixed point (R, G, B); they sum to 2^14.
const BT601_FIXED: [u32; 3] = [4899, 9617, 1868];
const BT601_SHIFT: u32 = 14;

/// Grey value of one RGB pixel by BT.601 with OpenCV's rounding.
#[inline]
pub fn bt601_gray(r: u8, g: u8, b: u8) -> u8 {
    let v = BT601_FIXED[0] * r as u32 + BT601_FIXED[1] * g as u32 + BT601_FIXED[2] * b as u32;
    ((v + (1 << (BT601_SHIFT - 1))) >> BT601_SHIFT) as u8
}

/// Converts interleaved RGB bytes (`3 * width * height`) to grey.
pub fn gray_from_rgb(width: usize, height: usize, rgb: &[u8]) -> Result<GrayImage> {
    if rgb.len() != width.saturating_mul(height).saturating_mul(3) {
        return Err(Error::InvalidData(format!(
            "RGB buffer of {} bytes for a {width}x{height} image",
            rgb.len()
        )));
    }
    let data = rgb
        .chunks_exact(3)
        .map(|p| bt601_gray(p[0], p[1], p[2]))
        .collect();
    GrayImage::new(width, height, data)
}

/// How images are read: pixel limit and optional resize.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ImageLoader {
    /// Images with more pixels than this are refused. By default, 100 Mpixel.
    pub max_pixels: u64,
    /// If set, images are resized (bilinear) to this width, keeping the aspect ratio.
    /// By default, images keep their size.
    pub width: Option<usize>,
}

impl Default for ImageLoader {
    fn default() -> Self {
        ImageLoader {
            max_pixels: DEFAULT_MAX_PIXELS,
            width: None,
        }
    }
}

/// A decoded image file, to be read as grey, as RGB, or both (a combination of descriptors
/// decodes once): exactly what [`ImageLoader::load_gray`] and [`ImageLoader::load_rgb`] give.
#[derive(Clone, Debug)]
pub struct Decoded {
    img: DynamicImage,
    path: std::path::PathBuf,
    width: Option<usize>,
}

impl Decoded {
    /// The file (or the name given for in-memory bytes) the image came from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The image as grey (BT.601, OpenCV's rounding), resized to the loader's width if set.
    pub fn gray(&self) -> Result<GrayImage> {
        self.clone().into_gray()
    }

    /// [`Decoded::gray`], consuming the image (no copy of a grey file's pixels).
    pub fn into_gray(self) -> Result<GrayImage> {
        let gray = to_gray(self.img, &self.path)?;
        match self.width {
            Some(w) if w != gray.width() => resize_to_width(&gray, w),
            _ => Ok(gray),
        }
    }

    /// The image as RGB (grey images give R = G = B), resized to the loader's width if set.
    pub fn rgb(&self) -> Result<RgbImage> {
        let (w, h) = (self.img.width() as usize, self.img.height() as usize);
        let rgb =
            RgbImage::new(w, h, self.img.to_rgb8().into_raw()).map_err(|e| Error::Decode {
                path: self.path.clone(),
                message: e.to_string(),
            })?;
        match self.width {
            Some(nw) if nw != w => crate::resize::resize_rgb_to_width(&rgb, nw),
            _ => Ok(rgb),
        }
    }
}

/// How raw 8-bit pixels are laid out ([`ImageLoader::from_pixels`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PixelLayout {
    /// One grey byte per pixel.
    Mono8,
    /// Red, green, blue.
    Rgb8,
    /// Blue, green, red (OpenCV's order).
    Bgr8,
}

impl PixelLayout {
    /// Bytes per pixel.
    pub fn channels(self) -> usize {
        match self {
            PixelLayout::Mono8 => 1,
            PixelLayout::Rgb8 | PixelLayout::Bgr8 => 3,
        }
    }
}

/// The widest `width` an [`ImageLoader`] resizes to.
pub const MAX_WIDTH: usize = 32_768;

impl ImageLoader {
    /// Checks the settings: a resize width of 1 ..= [`MAX_WIDTH`] pixels.
    pub fn check(&self) -> Result<()> {
        if self.max_pixels == 0 {
            // No image has no pixels: 0 would refuse every frame at run time (issue 29).
            return Err(Error::param(
                "max-pixels",
                "0 pixels refuses every image; at least 1 (default: 100000000)",
            ));
        }
        match self.width {
            Some(w) if w == 0 || w > MAX_WIDTH => Err(Error::param(
                "width",
                format!("{w} pixels; use 1..={MAX_WIDTH}"),
            )),
            _ => Ok(()),
        }
    }

    /// Reads and decodes the file at `path` once, for [`Decoded::gray`] and [`Decoded::rgb`].
    pub fn load(&self, path: &Path) -> Result<Decoded> {
        let bytes = read_image_file(path)?;
        Ok(Decoded {
            img: self.decode(&bytes, path)?,
            path: path.to_path_buf(),
            width: self.width,
        })
    }

    /// Reads the file at `path` as grey (then resized if configured).
    pub fn load_gray(&self, path: &Path) -> Result<GrayImage> {
        self.load(path)?.into_gray()
    }

    /// Reads the file at `path` as RGB (grey images give R = G = B), resized to the configured
    /// width if set.
    pub fn load_rgb(&self, path: &Path) -> Result<RgbImage> {
        self.load(path)?.rgb()
    }

    /// Decodes in-memory file bytes (JPEG, PNG, PPM/PGM) once, for [`Decoded::gray`] and
    /// [`Decoded::rgb`] (a compressed image from a robot's log, say); `path` names it in errors.
    pub fn decode_bytes(&self, bytes: &[u8], path: &Path) -> Result<Decoded> {
        Ok(Decoded {
            img: self.decode(bytes, path)?,
            path: path.to_path_buf(),
            width: self.width,
        })
    }

    /// Raw 8-bit pixels (`height` rows of `step` bytes, each row `width` pixels of `layout`
    /// first, padding after), checked against the pixel limit; `path` names them in errors.
    pub fn from_pixels(
        &self,
        layout: PixelLayout,
        (width, height, step): (u32, u32, usize),
        data: &[u8],
        path: &Path,
    ) -> Result<Decoded> {
        self.check_size(width, height, path)?;
        let err = |message: String| Error::Decode {
            path: path.to_path_buf(),
            message,
        };
        let channels = layout.channels();
        let row = width as usize * channels;
        if step < row {
            return Err(err(format!(
                "rows of {step} bytes cannot hold {width} pixels of {channels} byte(s)"
            )));
        }
        let need = step as u64 * height as u64;
        if data.len() as u64 != need {
            return Err(err(format!(
                "{} bytes of pixels for {height} rows of {step} bytes ({need})",
                data.len()
            )));
        }
        let mut pixels = Vec::with_capacity(row * height as usize);
        for r in data.chunks_exact(step.max(1)).take(height as usize) {
            let r = &r[..row];
            match layout {
                PixelLayout::Bgr8 => {
                    pixels.extend(r.chunks_exact(3).flat_map(|p| [p[2], p[1], p[0]]))
                }
                PixelLayout::Mono8 | PixelLayout::Rgb8 => pixels.extend_from_slice(r),
            }
        }
        let img = match layout {
            PixelLayout::Mono8 => {
                image::GrayImage::from_raw(width, height, pixels).map(DynamicImage::ImageLuma8)
            }
            PixelLayout::Rgb8 | PixelLayout::Bgr8 => {
                image::RgbImage::from_raw(width, height, pixels).map(DynamicImage::ImageRgb8)
            }
        }
        .ok_or_else(|| err(format!("{width}x{height} pixels do not fit their buffer")))?;
        Ok(Decoded {
            img,
            path: path.to_path_buf(),
            width: self.width,
        })
    }

    /// Decodes in-memory file bytes as grey; `path` is only used in error messages.
    pub fn decode_gray(&self, bytes: &[u8], path: &Path) -> Result<GrayImage> {
        self.decode_bytes(bytes, path)?.into_gray()
    }

    fn decode(&self, bytes: &[u8], path: &Path) -> Result<DynamicImage> {
        let decode_err = |e: image::ImageError| Error::Decode {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        let reader = || -> Result<ImageReader<Cursor<&[u8]>>> {
            let mut r = ImageReader::new(Cursor::new(bytes))
                .with_guessed_format()
                .map_err(|e| Error::io(path, e))?;
            if r.format().is_none() {
                if let Ok(f) = image::ImageFormat::from_path(path) {
                    r.set_format(f);
                }
            }
            if r.format().is_none() {
                return Err(Error::Decode {
                    path: path.to_path_buf(),
                    message: "unknown image format (expected JPEG, PNG, PPM or PGM)".into(),
                });
            }
            Ok(r)
        };
        let r = reader()?;
        if r.format() == Some(image::ImageFormat::Jpeg) {
            return self.decode_jpeg(bytes, path);
        }
        let (width, height) = r.into_dimensions().map_err(decode_err)?;
        let pixels = self.check_size(width, height, path)?;
        let mut r = reader()?;
        let mut limits = image::Limits::default();
        // Room for the widest pixel format (RGBA f32) plus decoder scratch.
        limits.max_alloc = Some(pixels.saturating_mul(16).saturating_add(64 << 20));
        r.limits(limits);
        r.decode().map_err(decode_err)
    }
}

impl ImageLoader {
    /// `width x height` as a pixel count, or the error when it, or the image resized to the
    /// loader's width, is over the pixel limit.
    fn check_size(&self, width: u32, height: u32, path: &Path) -> Result<u64> {
        self.check()?;
        let over = |width: u32, height: u32, pixels: u64| Error::ImageTooLarge {
            path: path.to_path_buf(),
            width,
            height,
            pixels,
            limit: self.max_pixels,
        };
        let pixels = width as u64 * height as u64;
        if pixels > self.max_pixels {
            return Err(over(width, height, pixels));
        }
        if let Some(w) = self.width.filter(|_| width > 0) {
            let h = ((height as f64 * w as f64 / width as f64).round() as u64).max(1);
            let resized = w as u64 * h;
            if resized > self.max_pixels {
                return Err(over(w as u32, h.min(u32::MAX as u64) as u32, resized));
            }
        }
        Ok(pixels)
    }

    /// Strict JPEG decoding; the output is the colour type the `image` crate would give (grey,
    /// grey + alpha, RGB or RGBA as stored; CMYK and YCCK as RGB), with the same pixels.
    fn decode_jpeg(&self, bytes: &[u8], path: &Path) -> Result<DynamicImage> {
        use zune_jpeg::zune_core::{
            bytestream::ZCursor, colorspace::ColorSpace, options::DecoderOptions,
        };
        let err = |message: String| Error::Decode {
            path: path.to_path_buf(),
            message,
        };
        crate::jpeg_markers::check(bytes).map_err(|m| err(format!("damaged JPEG: {m}")))?;
        let options = DecoderOptions::default()
            .set_strict_mode(true)
            .set_max_width(usize::MAX)
            .set_max_height(usize::MAX);
        let mut d = zune_jpeg::JpegDecoder::new_with_options(ZCursor::new(bytes), options);
        d.decode_headers()
            .map_err(|e| err(format!("damaged JPEG header: {e}")))?;
        let (w, h) = d
            .dimensions()
            .ok_or_else(|| err("JPEG header without dimensions".into()))?;
        let (width, height) = (w as u32, h as u32);
        self.check_size(width, height, path)?;
        // Every 8x8 block of the first component costs at least one bit of entropy-coded data
        // (a one-bit DC code), so a file shorter than blocks / 8 bytes cannot be whole.
        let blocks = w.div_ceil(8) as u64 * h.div_ceil(8) as u64;
        if (bytes.len() as u64) * 8 < blocks {
            return Err(err(format!(
                "the header says {width}x{height} ({blocks} blocks of 8x8), which {} bytes cannot hold: the file is truncated or its header is damaged",
                bytes.len()
            )));
        }
        let input = d
            .input_colorspace()
            .ok_or_else(|| err("JPEG header without a colour space".into()))?;
        let out = match input {
            ColorSpace::RGB | ColorSpace::RGBA | ColorSpace::Luma | ColorSpace::LumaA => input,
            _ => ColorSpace::RGB,
        };
        d.set_options(d.options().jpeg_set_out_colorspace(out));
        let raw = d
            .decode()
            .map_err(|e| err(format!("damaged JPEG data (truncated or corrupt): {e}")))?;
        let wrong = || err("the JPEG decoder returned a buffer of the wrong size".into());
        Ok(match out {
            ColorSpace::Luma => DynamicImage::ImageLuma8(
                image::GrayImage::from_raw(width, height, raw).ok_or_else(wrong)?,
            ),
            ColorSpace::LumaA => DynamicImage::ImageLumaA8(
                image::GrayAlphaImage::from_raw(width, height, raw).ok_or_else(wrong)?,
            ),
            ColorSpace::RGBA => DynamicImage::ImageRgba8(
                image::RgbaImage::from_raw(width, height, raw).ok_or_else(wrong)?,
            ),
            _ => DynamicImage::ImageRgb8(
                image::RgbImage::from_raw(width, height, raw).ok_or_else(wrong)?,
            ),
        })
    }
}

/// The bytes of the image file at `path`, within [`placekit_core::bounded_read::IMAGE`]; a
/// file whose first bytes are no image format placekit decodes (and whose name gives none) is
/// refused before the rest is read (`/dev/zero` named as an image used to be read for ever).
pub fn read_image_file(path: &Path) -> Result<Vec<u8>> {
    let by_name = image::ImageFormat::from_path(path).is_ok();
    placekit_core::bounded_read::read_binary(path, placekit_core::bounded_read::IMAGE, &|head| {
        if by_name || image::guess_format(head).is_ok() {
            Ok(())
        } else {
            Err("cannot decode image: unknown image format (expected JPEG, PNG, PPM or PGM)".into())
        }
    })
}

fn to_gray(img: DynamicImage, path: &Path) -> Result<GrayImage> {
    let (w, h) = (img.width() as usize, img.height() as usize);
    let wrap = |r: Result<GrayImage>| {
        r.map_err(|e| Error::Decode {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
    };
    match img {
        DynamicImage::ImageLuma8(g) => wrap(GrayImage::new(w, h, g.into_raw())),
        DynamicImage::ImageRgb8(rgb) => wrap(gray_from_rgb(w, h, rgb.as_raw())),
        other if other.color().has_color() => {
            let rgb = other.to_rgb8();
            wrap(gray_from_rgb(w, h, rgb.as_raw()))
        }
        other => wrap(GrayImage::new(w, h, other.to_luma8().into_raw())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn raw_pixels_in_any_layout_give_the_same_image() {
        let loader = ImageLoader::default();
        let name = Path::new("frame");
        // 2x2 RGB, rows padded to 8 bytes.
        let rgb: [u8; 12] = [10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 110, 120];
        let padded: Vec<u8> = rgb
            .chunks(6)
            .flat_map(|r| r.iter().copied().chain([0, 0]))
            .collect();
        let bgr: Vec<u8> = padded
            .chunks(8)
            .flat_map(|r| {
                r[..6]
                    .chunks(3)
                    .flat_map(|p| [p[2], p[1], p[0]])
                    .chain([9, 9])
                    .collect::<Vec<u8>>()
            })
            .collect();
        let a = loader
            .from_pixels(PixelLayout::Rgb8, (2, 2, 8), &padded, name)
            .unwrap();
        let b = loader
            .from_pixels(PixelLayout::Bgr8, (2, 2, 8), &bgr, name)
            .unwrap();
        assert_eq!(a.rgb().unwrap().as_slice(), &rgb);
        assert_eq!(b.rgb().unwrap().as_slice(), &rgb);
        assert_eq!(a.gray().unwrap(), b.gray().unwrap());
        assert_eq!(a.gray().unwrap().get(0, 0), bt601_gray(10, 20, 30));
        let mono = loader
            .from_pixels(PixelLayout::Mono8, (3, 1, 3), &[1, 2, 3], name)
            .unwrap();
        assert_eq!(mono.gray().unwrap().as_slice(), &[1, 2, 3]);
    }

    #[test]
    fn raw_pixels_that_do_not_fit_are_named_errors() {
        let loader = ImageLoader {
            max_pixels: 100,
            ..ImageLoader::default()
        };
        let name = Path::new("bag.mcap#3");
        let e = |r: Result<Decoded>| r.err().map(|e| e.to_string()).unwrap_or_default();
        let short = e(loader.from_pixels(PixelLayout::Rgb8, (2, 2, 6), &[0; 11], name));
        assert!(
            short.contains("bag.mcap#3") && short.contains("11 bytes"),
            "{short}"
        );
        let narrow = e(loader.from_pixels(PixelLayout::Rgb8, (4, 1, 8), &[0; 8], name));
        assert!(narrow.contains("rows of 8 bytes"), "{narrow}");
        let large = e(loader.from_pixels(PixelLayout::Mono8, (11, 10, 11), &[0; 110], name));
        assert!(large.contains("over the limit"), "{large}");
    }

    #[test]
    fn bt601_matches_opencv_fixed_point() {
        assert_eq!(bt601_gray(0, 0, 0), 0);
        assert_eq!(bt601_gray(255, 255, 255), 255);
        // 0.299*255 = 76.245 -> 76; 0.587*255 = 149.685 -> 150; 0.114*255 = 29.07 -> 29
        assert_eq!(bt601_gray(255, 0, 0), 76);
        assert_eq!(bt601_gray(0, 255, 0), 150);
        assert_eq!(bt601_gray(0, 0, 255), 29);
        // OpenCV gives 124 for (100, 150, 50): 29.9 + 88.05 + 5.7 = 123.65
        assert_eq!(bt601_gray(100, 150, 50), 124);
    }

    #[test]
    fn corrupt_and_unknown_files_give_named_errors() {
        let l = ImageLoader::default();
        let e = l
            .decode_gray(b"not an image", Path::new("x.bin"))
            .unwrap_err();
        assert!(e.to_string().contains("x.bin"), "{e}");
        // A JPEG header followed by garbage.
        let e = l
            .decode_gray(
                &[0xFF, 0xD8, 0xFF, 0xE0, 0, 0x10, 1, 2, 3],
                Path::new("bad.jpg"),
            )
            .unwrap_err();
        assert!(e.to_string().contains("bad.jpg"), "{e}");
    }

    #[test]
    fn pixel_limit_is_checked_before_decoding() {
        // A PGM header claiming 20000 x 20000 pixels with no data behind it.
        let bytes = b"P5\n20000 20000\n255\n";
        let l = ImageLoader {
            max_pixels: 1000,
            width: None,
        };
        match l.decode_gray(bytes, Path::new("huge.pgm")) {
            Err(Error::ImageTooLarge { pixels, .. }) => assert_eq!(pixels, 400_000_000),
            other => panic!("expected ImageTooLarge, got {other:?}"),
        }
        // A small image whose resize to `width` would exceed the limit, and widths refused.
        let small = b"P5\n40 30\n255\n";
        let wide = ImageLoader {
            max_pixels: 1_000_000,
            width: Some(20_000),
        };
        match wide.decode_gray(small, Path::new("small.pgm")) {
            Err(Error::ImageTooLarge { width, height, .. }) => {
                assert_eq!((width, height), (20_000, 15_000))
            }
            other => panic!("expected ImageTooLarge, got {other:?}"),
        }
        for w in [0, MAX_WIDTH + 1] {
            let l = ImageLoader {
                width: Some(w),
                ..ImageLoader::default()
            };
            assert!(matches!(l.check(), Err(Error::InvalidParameter { .. })));
        }
    }

    #[test]
    fn pgm_and_ppm_round_trip() {
        let pgm = b"P5\n3 2\n255\n\x00\x10\x20\x30\x40\x50";
        let g = ImageLoader::default()
            .decode_gray(pgm, Path::new("a.pgm"))
            .unwrap();
        assert_eq!((g.width(), g.height()), (3, 2));
        assert_eq!(g.as_slice(), &[0, 16, 32, 48, 64, 80]);
        let ppm = b"P6\n1 1\n255\n\x64\x96\x32";
        let g = ImageLoader::default()
            .decode_gray(ppm, Path::new("a.ppm"))
            .unwrap();
        assert_eq!(g.as_slice(), &[124]);
    }

    #[test]
    fn loader_resizes_to_width() {
        let pgm = b"P5\n4 2\n255\n\x00\x10\x20\x30\x40\x50\x60\x70";
        let l = ImageLoader {
            width: Some(2),
            ..ImageLoader::default()
        };
        let g = l.decode_gray(pgm, Path::new("a.pgm")).unwrap();
        assert_eq!((g.width(), g.height()), (2, 1));
    }
}
