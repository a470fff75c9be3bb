//! Linear RGB images: reading and writing OpenEXR, writing PNG with exposure and tone mapping,
//! and writing every file through a temporary name so that a failed write leaves no partial file.

use crate::Error;
use std::path::Path;

/// A linear-RGB image in `f32`, row-major, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub data: Vec<[f32; 3]>,
}

impl Image {
    /// A black image.
    pub fn new(width: usize, height: usize) -> Image {
        Image { width, height, data: vec![[0.0; 3]; width * height] }
    }

    /// An image filled with one colour.
    pub fn filled(width: usize, height: usize, c: [f32; 3]) -> Image {
        Image { width, height, data: vec![c; width * height] }
    }

    /// The pixel at column `x`, row `y`.
    #[inline]
    pub fn get(&self, x: usize, y: usize) -> [f32; 3] {
        self.data[y * self.width + x]
    }

    /// Set the pixel at column `x`, row `y`.
    #[inline]
    pub fn set(&mut self, x: usize, y: usize, c: [f32; 3]) {
        self.data[y * self.width + x] = c;
    }

    /// The mean of each channel.
    pub fn mean(&self) -> [f64; 3] {
        let mut s = [0.0f64; 3];
        for p in &self.data {
            for c in 0..3 {
                s[c] += p[c] as f64;
            }
        }
        let n = self.data.len().max(1) as f64;
        s.map(|v| v / n)
    }

    /// The sub-image of `w` x `h` pixels whose top-left corner is (`x0`, `y0`).
    pub fn crop(&self, x0: usize, y0: usize, w: usize, h: usize) -> Image {
        let mut out = Image::new(w, h);
        for y in 0..h {
            for x in 0..w {
                out.set(x, y, self.get(x0 + x, y0 + y));
            }
        }
        out
    }

    /// Copy `src` into this image with its top-left corner at (`x0`, `y0`), clipped.
    pub fn blit(&mut self, src: &Image, x0: usize, y0: usize) {
        for y in 0..src.height.min(self.height.saturating_sub(y0)) {
            for x in 0..src.width.min(self.width.saturating_sub(x0)) {
                self.set(x0 + x, y0 + y, src.get(x, y));
            }
        }
    }

    /// Read an OpenEXR file's RGB channels (at most [`MAX_EXR_PIXELS`] pixels) (the first layer that has them, largest resolution
    /// level). Rejects empty images and non-finite pixels; negative values are set to zero.
    pub fn read_exr(path: &Path) -> Result<Image, Error> {
        use exr::prelude::{ReadChannels, ReadLayers};
        let what = || format!("cannot read EXR '{}'", path.display());
        if !path.is_file() {
            let reason = match std::fs::metadata(path) {
                Err(e) => brdfkit::material::io_reason(&e),
                Ok(_) => "not a file".to_string(),
            };
            return Err(Error::new(format!("{}: {reason}", what())));
        }
        // The header says how large the image is: refuse what would not fit before allocating it.
        let meta = exr::meta::MetaData::read_from_file(path, false)
            .map_err(|e| Error::new(format!("{}: {}", what(), exr_reason(&e))))?;
        if let Some(h) = meta.headers.iter().find(|h| h.layer_size.area() > MAX_EXR_PIXELS) {
            return Err(Error::new(format!(
                "{}: its {} x {} pixels are more than an image brdfkit reads ({} pixels at most)",
                what(),
                h.layer_size.width(),
                h.layer_size.height(),
                MAX_EXR_PIXELS
            )));
        }
        let img = exr::prelude::read()
            .no_deep_data()
            .largest_resolution_level()
            .rgb_channels(
                |res, _| Image::new(res.width(), res.height()),
                |img: &mut Image, pos, (r, g, b): (f32, f32, f32)| img.set(pos.x(), pos.y(), [r, g, b]),
            )
            .first_valid_layer()
            .all_attributes()
            .from_file(path)
            .map_err(|e| Error::new(format!("{}: {}", what(), exr_reason(&e))))?;
        let mut image = img.layer_data.channel_data.pixels;
        if image.width == 0 || image.height == 0 {
            return Err(Error::new(format!("{}: the image has no pixels", what())));
        }
        for (i, p) in image.data.iter_mut().enumerate() {
            if p.iter().any(|v| !v.is_finite()) {
                let (x, y) = (i % img.layer_data.size.width(), i / img.layer_data.size.width());
                return Err(Error::new(format!(
                    "EXR '{}' has a non-finite pixel (NaN or infinity) at x={x}, y={y}",
                    path.display()
                )));
            }
            for v in p.iter_mut() {
                *v = v.max(0.0);
            }
        }
        Ok(image)
    }

    /// Encode as a 32-bit float RGB OpenEXR file (linear values), ZIP-compressed when that
    /// pays: noisy radiance (a render) leaves lossless compression almost nothing to remove, at
    /// a cost of more time than the rest of the encoding, and is stored uncompressed.
    pub fn encode_exr(&self) -> Result<Vec<u8>, Error> {
        use exr::prelude::{
            Blocks, Compression, Encoding, Layer, LayerAttributes, LineOrder, SpecificChannels, Vec2, WritableImage,
        };
        let compression = if self.zip_pays() { Compression::ZIP16 } else { Compression::Uncompressed };
        let channels = SpecificChannels::rgb(|pos: Vec2<usize>| {
            let p = self.get(pos.x(), pos.y());
            (p[0], p[1], p[2])
        });
        let layer = Layer::new(
            (self.width, self.height),
            LayerAttributes::default(),
            Encoding { compression, blocks: Blocks::ScanLines, line_order: LineOrder::Increasing },
            channels,
        );
        let mut buf = std::io::Cursor::new(Vec::new());
        exr::image::Image::from_layer(layer)
            .write()
            .to_buffered(&mut buf)
            .map_err(|e| Error::new(format!("cannot encode EXR: {}", exr_reason(&e))))?;
        Ok(buf.into_inner())
    }

    /// Whether ZIP compression shrinks the first block of 16 rows (as EXR lays it out: each
    /// row's B, G, R samples, bytes split into even and odd halves, then differenced) by more
    /// than a tenth, with the fastest deflate level.
    fn zip_pays(&self) -> bool {
        let rows = self.height.min(16);
        let mut raw = Vec::with_capacity(rows * self.width * 12);
        for y in 0..rows {
            for c in [2, 1, 0] {
                for x in 0..self.width {
                    raw.extend_from_slice(&self.get(x, y)[c].to_le_bytes());
                }
            }
        }
        if raw.is_empty() {
            return false;
        }
        let mut t: Vec<u8> = raw.iter().step_by(2).chain(raw.iter().skip(1).step_by(2)).copied().collect();
        debug_assert_eq!(t.len(), raw.len());
        for i in (1..t.len()).rev() {
            t[i] = t[i].wrapping_sub(t[i - 1]).wrapping_add(128);
        }
        miniz_oxide::deflate::compress_to_vec_zlib(&t, 1).len() * 10 < raw.len() * 9
    }

    /// Tone-map to 8-bit sRGB: multiply by 2^`exposure`, apply `tonemap`, then the sRGB transfer
    /// curve.
    pub fn to_srgb8(&self, exposure: f64, tonemap: ToneMap) -> Vec<u8> {
        let scale = 2f64.powf(exposure) as f32;
        let mut out = Vec::with_capacity(self.data.len() * 3);
        for p in &self.data {
            let m = tonemap.apply([p[0] * scale, p[1] * scale, p[2] * scale]);
            for c in m {
                out.push((linear_to_srgb(c) * 255.0 + 0.5).clamp(0.0, 255.0) as u8);
            }
        }
        out
    }

    /// Encode as an 8-bit sRGB PNG.
    pub fn encode_png(&self, exposure: f64, tonemap: ToneMap) -> Result<Vec<u8>, Error> {
        encode_png_rgb8(self.width, self.height, &self.to_srgb8(exposure, tonemap))
    }

    /// Write the image to `path`: OpenEXR (linear) for `.exr`, PNG (sRGB, tone-mapped) for
    /// `.png`. The file is written under a temporary name and renamed, so a failure leaves none.
    pub fn save(&self, path: &Path, exposure: f64, tonemap: ToneMap) -> Result<(), Error> {
        let bytes = match output_kind(path)? {
            OutputKind::Exr => self.encode_exr()?,
            OutputKind::Png => self.encode_png(exposure, tonemap)?,
        };
        write_atomic(path, &bytes)
    }
}

/// The image formats that `Image::save` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputKind {
    Exr,
    Png,
}

/// The format named by a path's extension (`.exr` or `.png`, any case).
pub fn output_kind(path: &Path) -> Result<OutputKind, Error> {
    match path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref() {
        Some("exr") => Ok(OutputKind::Exr),
        Some("png") => Ok(OutputKind::Png),
        _ => Err(Error::new(format!("output '{}' must end in .exr or .png", path.display()))),
    }
}

/// Encode 8-bit RGB pixels as PNG.
pub fn encode_png_rgb8(width: usize, height: usize, rgb: &[u8]) -> Result<Vec<u8>, Error> {
    use image::ImageEncoder;
    let mut buf = Vec::new();
    image::codecs::png::PngEncoder::new(&mut buf)
        .write_image(rgb, width as u32, height as u32, image::ExtendedColorType::Rgb8)
        .map_err(|e| Error::new(format!("cannot encode PNG: {e}")))?;
    Ok(buf)
}

/// Decode a PNG (or other format the `image` crate reads here) to 8-bit RGB.
pub fn decode_png_rgb8(bytes: &[u8]) -> Result<(usize, usize, Vec<u8>), Error> {
    let img = image::load_from_memory_with_format(bytes, image::ImageFormat::Png)
        .map_err(|e| Error::new(format!("cannot decode PNG: {e}")))?
        .to_rgb8();
    Ok((img.width() as usize, img.height() as usize, img.into_raw()))
}

fn exr_reason(e: &exr::error::Error) -> String {
    match e {
        exr::error::Error::Io(io) => brdfkit::material::io_reason(io),
        other => other.to_string(),
    }
}

/// The largest image read, in pixels: 2^27, 1.5 GiB of RGB f32 (a 16384 x 8192 environment map).
pub const MAX_EXR_PIXELS: usize = 1 << 27;

/// Write `bytes` to `path` through a temporary file in the same folder, renamed into place
/// ([`brdfkit::fileio::write_atomically`]): readers never see a partial file, and a failure or a
/// signal leaves nothing behind.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    if path.file_name().is_none() {
        return Err(Error::new(format!("cannot write '{}': not a file name", path.display())));
    }
    brdfkit::fileio::write_atomically(path, |w| w.write_all(bytes))
        .map_err(|e| Error::new(format!("cannot write '{}': {}", path.display(), brdfkit::fileio::reason(&e))))
}

/// How linear radiance is compressed into [0, 1] before the sRGB curve.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ToneMap {
    /// Clip each channel at 1: values below 1 are shown exactly.
    #[default]
    Clamp,
    /// Reinhard et al. 2002 on luminance: L / (1 + L), the colour's ratios kept.
    Reinhard,
    /// Narkowicz's 2015 fit of the ACES filmic curve, per channel.
    Aces,
}

impl ToneMap {
    /// The names accepted on the command line.
    pub const NAMES: &'static [&'static str] = &["clamp", "reinhard", "aces"];

    /// Parse a name from `NAMES`.
    pub fn from_name(s: &str) -> Option<ToneMap> {
        match s {
            "clamp" => Some(ToneMap::Clamp),
            "reinhard" => Some(ToneMap::Reinhard),
            "aces" => Some(ToneMap::Aces),
            _ => None,
        }
    }

    /// Map one linear colour into [0, 1].
    #[inline]
    pub fn apply(self, c: [f32; 3]) -> [f32; 3] {
        match self {
            ToneMap::Clamp => c.map(|v| v.clamp(0.0, 1.0)),
            ToneMap::Reinhard => {
                let l = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
                if l <= 0.0 {
                    return [0.0; 3];
                }
                let s = 1.0 / (1.0 + l);
                c.map(|v| (v * s).clamp(0.0, 1.0))
            }
            ToneMap::Aces => c.map(|x| {
                // Narkowicz 2015, "ACES Filmic Tone Mapping Curve".
                let x = x.max(0.0);
                ((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)).clamp(0.0, 1.0)
            }),
        }
    }
}

/// The sRGB transfer function (IEC 61966-2-1) of a linear value in [0, 1].
#[inline]
pub fn linear_to_srgb(v: f32) -> f32 {
    let v = v.clamp(0.0, 1.0);
    if v <= 0.003_130_8 { 12.92 * v } else { 1.055 * v.powf(1.0 / 2.4) - 0.055 }
}

/// The inverse of `linear_to_srgb`.
#[inline]
pub fn srgb_to_linear(v: f32) -> f32 {
    let v = v.clamp(0.0, 1.0);
    if v <= 0.040_45 { v / 12.92 } else { ((v + 0.055) / 1.055).powf(2.4) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trip_and_tonemaps_stay_in_range() {
        for i in 0..=100 {
            let v = i as f32 / 100.0;
            assert!((srgb_to_linear(linear_to_srgb(v)) - v).abs() < 1e-5);
        }
        for t in [ToneMap::Clamp, ToneMap::Reinhard, ToneMap::Aces] {
            for v in [0.0f32, 0.2, 1.0, 10.0, 1e6] {
                let m = t.apply([v, v * 0.5, 0.0]);
                assert!(m.iter().all(|c| (0.0..=1.0).contains(c)), "{t:?} {v} {m:?}");
            }
        }
        assert_eq!(ToneMap::Clamp.apply([0.25, 2.0, -1.0]), [0.25, 1.0, 0.0]);
    }

    #[test]
    fn exr_round_trip_in_memory() {
        let mut img = Image::new(5, 3);
        img.set(4, 2, [1.5, 0.25, 1e3]);
        let bytes = img.encode_exr().unwrap();
        let dir = std::env::temp_dir().join(format!("brdfkit-render-exr-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.exr");
        write_atomic(&p, &bytes).unwrap();
        let back = Image::read_exr(&p).unwrap();
        assert_eq!(back, img);
        assert!(img.zip_pays());
        // Noise is stored uncompressed, and reads back as well.
        let mut s = brdfkit::sampling::Sampler::new(1, 2);
        let mut noisy = Image::new(40, 20);
        for p in &mut noisy.data {
            *p = [s.next_1d() as f32, s.next_1d() as f32, s.next_1d() as f32];
        }
        assert!(!noisy.zip_pays());
        write_atomic(&p, &noisy.encode_exr().unwrap()).unwrap();
        assert_eq!(Image::read_exr(&p).unwrap(), noisy);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn failed_write_leaves_no_file() {
        let p = Path::new("/nonexistent-dir-brdfkit/x.png");
        let e = Image::new(2, 2).save(p, 0.0, ToneMap::Clamp).unwrap_err();
        assert!(e.to_string().contains("cannot write"), "{e}");
        assert!(output_kind(Path::new("a.jpg")).is_err());
    }
}
