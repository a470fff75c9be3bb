//! Composite pictures: labelled grids of spheres, parameter sweeps over a material description,
//! and the gallery of every model.

use crate::Error;
use crate::env::EnvMap;
use crate::font;
use crate::image::{Image, ToneMap};
use crate::plot::Raster;
use crate::render::{Settings, render, tile_count};
use crate::scene::{Camera, Light, Scene};
use brdfkit::material::MaterialDesc;
use brdfkit::{Bsdf, Rgb, Vec3};
use serde_json::Value;
use std::sync::Arc;
use std::sync::atomic::AtomicUsize;

/// Label colour and band background of labelled grids.
const LABEL_INK: [u8; 3] = [235, 235, 235];
const LABEL_BG: [u8; 3] = [24, 24, 24];

/// The font scale for labels under cells `cell` pixels wide.
pub fn label_scale(cell: usize) -> usize {
    if cell >= 150 { 2 } else { 1 }
}

/// Split a label into at most two lines that fit `max_w` pixels at `scale` (`wrap_label_lines`).
pub fn wrap_label(text: &str, max_w: usize, scale: usize) -> Vec<String> {
    wrap_label_lines(text, max_w, scale, 2)
}

/// Split a label into at most `max_lines` lines that fit `max_w` pixels at `scale`, breaking
/// after a '-', ' ', '.' or ',' where possible; a last line that is still too long is shortened
/// with a trailing "~".
pub fn wrap_label_lines(text: &str, max_w: usize, scale: usize, max_lines: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut rest = text.to_string();
    while lines.len() + 1 < max_lines.max(1) && font::text_width(&rest, scale) > max_w {
        let (first, tail) = split_line(&rest, max_w, scale);
        lines.push(first);
        rest = tail;
    }
    lines.push(font::fit_text(&rest, max_w, scale));
    lines
}

/// The longest head of `text` that fits `max_w`, cut after a break character where there is
/// one, and the rest.
fn split_line(text: &str, max_w: usize, scale: usize) -> (String, String) {
    let chars: Vec<char> = text.chars().collect();
    let fits = max_w.div_ceil(scale).div_ceil(font::ADVANCE).max(1);
    let mut cut = None;
    for (i, c) in chars.iter().enumerate().take(fits.min(chars.len())) {
        if matches!(c, '-' | ' ' | '.' | ',')
            && font::text_width(&chars[..=i].iter().collect::<String>(), scale) <= max_w
        {
            cut = Some(i + 1);
        }
    }
    let cut = cut.unwrap_or_else(|| {
        (1..chars.len())
            .rev()
            .find(|&i| font::text_width(&chars[..i].iter().collect::<String>(), scale) <= max_w)
            .unwrap_or(1)
    });
    let first: String = chars[..cut].iter().collect::<String>().trim_end().to_string();
    let rest: String = chars[cut..].iter().collect::<String>().trim_start().to_string();
    (first, rest)
}

/// The layout of a grid picture: `cols` x `rows` cells, each `cell` pixels square, with
/// `labels[i]` centred under cell i (row by row) and an optional title on top.
#[derive(Clone, Debug)]
pub struct GridLayout<'a> {
    pub cols: usize,
    pub rows: usize,
    pub cell: usize,
    pub labels: &'a [String],
    pub title: Option<&'a str>,
}

/// Tone-map a rendered grid and insert a label band under each row (and the title band).
pub fn labelled_grid(img: &Image, layout: &GridLayout, exposure: f64, tonemap: ToneMap) -> Raster {
    let GridLayout { cols, rows, cell, labels, title } = *layout;
    let src = Raster::from_image(img, exposure, tonemap);
    let scale = label_scale(cell);
    // Up to three lines, so that a long name ("ashikhmin-shirley-aluminium") is not cut.
    let wrapped: Vec<Vec<String>> =
        labels.iter().map(|l| wrap_label_lines(l, cell.saturating_sub(6), scale, 3)).collect();
    let lines = wrapped.iter().map(Vec::len).max().unwrap_or(1);
    let line_h = font::line_height(scale);
    let band = lines * line_h + 6;
    let title_h = if title.is_some() { font::line_height(2) + 10 } else { 0 };
    let mut out = Raster::new(cols * cell, title_h + rows * (cell + band), LABEL_BG);
    if let Some(t) = title {
        let t = font::fit_text(t, out.width.saturating_sub(8), 2);
        let x = (out.width as i64 - font::text_width(&t, 2) as i64) / 2;
        out.text(&t, x.max(4), 6, 2, LABEL_INK);
    }
    for r in 0..rows {
        let mut strip = Raster::new(src.width, cell, [0, 0, 0]);
        for y in 0..cell.min(src.height.saturating_sub(r * cell)) {
            for x in 0..src.width {
                strip.data[y * src.width + x] = src.get(x, r * cell + y);
            }
        }
        let y0 = title_h + r * (cell + band);
        out.blit(&strip, 0, y0);
        for c in 0..cols {
            if let Some(label) = wrapped.get(r * cols + c) {
                for (k, l) in label.iter().enumerate() {
                    let x = (c * cell) as i64 + (cell as i64 - font::text_width(l, scale) as i64) / 2;
                    out.text(l, x, (y0 + cell + 3 + k * line_h) as i64, scale, LABEL_INK);
                }
            }
        }
    }
    out
}

/// The lighting that the cells of a grid share.
#[derive(Clone, Debug, Default)]
pub struct CellLighting {
    pub env: Option<Arc<EnvMap>>,
    pub lights: Vec<Light>,
    pub ambient: Rgb,
    pub show_background: bool,
}

/// Vertical field of view of a cell's camera, in degrees: a little wider than the default
/// view's, so that the unit sphere fills most of the cell with a margin.
pub const CELL_FOV: f64 = 34.0;

/// Tiles (as counted by a render's progress) of `n` cells of `cell` pixels.
pub fn cells_tile_count(n: usize, cell: usize) -> usize {
    n * tile_count(cell, cell)
}

/// Render each material alone on the unit sphere at the origin, seen from (0, 0, 4), into the
/// cells of a grid `cols` wide (row by row), so that the spheres look as `brdfkit render` shows
/// them and do not light each other. Every cell uses the same seed and `settings.spp` samples.
pub fn render_cells(
    bsdfs: &[Bsdf],
    cols: usize,
    cell: usize,
    lighting: &CellLighting,
    settings: &Settings,
    progress: Option<&AtomicUsize>,
) -> Result<Image, Error> {
    Ok(render_cells_to_noise(bsdfs, cols, cell, lighting, settings, None, progress)?.0)
}

/// How noisy a cell may be: a cell whose relative noise at `settings.spp` is above the target
/// gets more samples, (noise / target)^2 times as many (the noise of a Monte Carlo estimate
/// falls as one over the square root of the samples), up to `max_spp`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NoiseTarget {
    /// The relative noise to reach; None: that of the median cell at `settings.spp`, so that no
    /// cell is grainier than most.
    pub relative: Option<f64>,
    pub max_spp: usize,
}

/// `render_cells`, with more samples for the cells that are noisier than `target`: the rough
/// refraction of a glass sphere, for one, is about twice as grainy as an opaque sphere at the
/// same samples under the studio (19% against 9% relative noise at 64 samples).
///
/// Each cell is rendered as two independent halves of `settings.spp` samples (other seeds of
/// the same sampler); the difference of the halves estimates the noise of their mean, as the
/// root-mean-square over the pixels that see the sphere divided by their mean luminance. A cell
/// above the target then gets one more render with the samples still needed, averaged in by
/// its samples, so that it stays an unbiased estimate with the total count.
/// `progress` counts the first half's tiles of each cell. Returns the image and the samples
/// per pixel each cell took.
pub fn render_cells_to_noise(
    bsdfs: &[Bsdf],
    cols: usize,
    cell: usize,
    lighting: &CellLighting,
    settings: &Settings,
    target: Option<NoiseTarget>,
    progress: Option<&AtomicUsize>,
) -> Result<(Image, Vec<usize>), Error> {
    let cols = cols.clamp(1, bsdfs.len().max(1));
    let rows = bsdfs.len().div_ceil(cols);
    let scenes: Vec<Scene> = bsdfs
        .iter()
        .map(|b| {
            let mut scene = Scene::single(b.clone(), lighting.env.clone(), cell, cell);
            scene.camera = Camera::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Vec3::Y, CELL_FOV, cell, cell);
            scene.lights = lighting.lights.clone();
            scene.ambient = lighting.ambient;
            scene.show_background = lighting.show_background;
            scene
        })
        .collect();
    // Every cell at settings.spp: (sum of sample-weighted passes, samples, noise).
    let mut cells = Vec::with_capacity(scenes.len());
    for scene in &scenes {
        cells.push(match target {
            Some(_) if settings.spp >= 2 => halves(scene, settings, progress)?,
            _ => (render(scene, settings, progress)?.image, settings.spp, 0.0),
        });
    }
    if let Some(t) = target.filter(|_| settings.spp >= 2) {
        let goal = t.relative.unwrap_or_else(|| {
            let mut noise: Vec<f64> = cells.iter().map(|c| c.2).filter(|n| n.is_finite()).collect();
            noise.sort_by(f64::total_cmp);
            noise.get(noise.len() / 2).copied().unwrap_or(0.0)
        });
        for (scene, (sum, n, noise)) in scenes.iter().zip(&mut cells) {
            let wanted = (settings.spp as f64 * (*noise / goal).powi(2)).ceil();
            if goal > 0.0 && noise.is_finite() && wanted > *n as f64 && t.max_spp > *n {
                let extra = (wanted.min(t.max_spp as f64) as usize).saturating_sub(*n);
                let s = Settings { spp: extra, seed: settings.seed ^ PASS_SEEDS[1], ..*settings };
                *sum = weighted_sum(sum, &render(scene, &s, None)?.image, extra as f32);
                *n += extra;
            }
        }
        for (sum, n, _) in &mut cells {
            let inv = 1.0 / *n as f32;
            for p in &mut sum.data {
                *p = p.map(|v| v * inv);
            }
        }
    }
    let mut out = Image::new(cols * cell, rows * cell);
    for (i, (img, _, _)) in cells.iter().enumerate() {
        out.blit(img, (i % cols) * cell, (i / cols) * cell);
    }
    Ok((out, cells.iter().map(|c| c.1).collect()))
}

/// Seeds of a cell's independent passes after the first.
const PASS_SEEDS: [u64; 2] = [0x9e37_79b9_7f4a_7c15, 0xd1b5_4a32_d192_ed03];

/// A cell as two independent halves of `settings.spp` samples: their sum weighted by samples,
/// the samples, and the relative noise of their mean.
fn halves(scene: &Scene, settings: &Settings, progress: Option<&AtomicUsize>) -> Result<(Image, usize, f64), Error> {
    let half_a = settings.spp / 2;
    let half_b = settings.spp - half_a;
    let a = render(scene, &Settings { spp: half_a, ..*settings }, progress)?.image;
    let b = render(scene, &Settings { spp: half_b, seed: settings.seed ^ PASS_SEEDS[0], ..*settings }, None)?.image;
    let mut sum = weighted_sum(&Image::new(a.width, a.height), &a, half_a as f32);
    sum = weighted_sum(&sum, &b, half_b as f32);
    Ok((sum, settings.spp, relative_noise(scene, &a, &b)))
}

/// `acc + w img`, pixel by pixel.
fn weighted_sum(acc: &Image, img: &Image, w: f32) -> Image {
    let mut out = acc.clone();
    for (o, p) in out.data.iter_mut().zip(&img.data) {
        for c in 0..3 {
            o[c] += w * p[c];
        }
    }
    out
}

/// The relative noise of the mean of two independent renders `a` and `b` of `scene`: over the
/// pixels whose centre sees a sphere, the root-mean-square of (L_a - L_b) / 2 (luminance) over
/// the mean of (L_a + L_b) / 2. Zero where no pixel sees a sphere; infinite for a black sphere
/// that is noisy.
pub fn relative_noise(scene: &Scene, a: &Image, b: &Image) -> f64 {
    let lum = |p: [f32; 3]| brdfkit::math::luminance(p[0] as f64, p[1] as f64, p[2] as f64);
    let (mut sq, mut mean, mut n) = (0.0, 0.0, 0usize);
    for y in 0..a.height {
        for x in 0..a.width {
            let d = scene.camera.ray_direction(x as f64 + 0.5, y as f64 + 0.5);
            if scene.intersect(scene.camera.position, d, f64::INFINITY, None).is_none() {
                continue;
            }
            let (la, lb) = (lum(a.get(x, y)), lum(b.get(x, y)));
            sq += 0.25 * (la - lb) * (la - lb);
            mean += 0.5 * (la + lb);
            n += 1;
        }
    }
    if n == 0 || sq == 0.0 {
        return 0.0;
    }
    (sq / n as f64).sqrt() / (mean / n as f64)
}

/// One `--vary FIELD=v1,v2,...` of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Vary {
    /// A dotted path into the material description, e.g. `distribution.alpha` or
    /// `components[1].weight` (`components.1.weight` also works).
    pub field: String,
    pub values: Vec<Value>,
}

impl Vary {
    /// Parse `FIELD=v1,v2,...`; each value is JSON (a number, `[r,g,b]`, `"text"`, `true`) or,
    /// failing that, a bare string. Commas inside brackets or braces belong to the value.
    pub fn parse(s: &str) -> Result<Vary, Error> {
        let (field, list) = s
            .split_once('=')
            .ok_or_else(|| Error::new(format!("--vary '{s}' must be FIELD=v1,v2,... (for example exponent=10,100)")))?;
        let field = field.trim();
        if field.is_empty() {
            return Err(Error::new(format!("--vary '{s}' has no field name before '='")));
        }
        let mut values = Vec::new();
        let (mut depth, mut start) = (0i32, 0usize);
        let bytes = list.as_bytes();
        for i in 0..=bytes.len() {
            let end = i == bytes.len();
            if !end {
                match bytes[i] {
                    b'[' | b'{' => depth += 1,
                    b']' | b'}' => depth -= 1,
                    _ => {}
                }
            }
            if end || (bytes[i] == b',' && depth == 0) {
                let item = list[start..i].trim();
                if item.is_empty() {
                    return Err(Error::new(format!("--vary {field}: empty value in '{list}'")));
                }
                values.push(serde_json::from_str(item).unwrap_or_else(|_| Value::String(item.to_string())));
                start = i + 1;
            }
        }
        if values.len() > 64 {
            return Err(Error::new(format!("--vary {field}: at most 64 values, got {}", values.len())));
        }
        Ok(Vary { field: field.to_string(), values })
    }

    /// The last segment of the field path, for labels.
    pub fn short_name(&self) -> &str {
        self.field.rsplit(['.', '[']).next().unwrap_or(&self.field).trim_end_matches(']')
    }
}

/// Split a dotted path with optional `[i]` indices into keys.
fn path_keys(path: &str) -> Vec<String> {
    path.replace('[', ".").replace(']', "").split('.').filter(|k| !k.is_empty()).map(str::to_string).collect()
}

/// Set the field at `path` of a JSON material description to `value`. Every intermediate key
/// must exist; the last may be new (the schema then decides whether it is allowed).
pub fn set_field(v: &mut Value, path: &str, value: Value) -> Result<(), Error> {
    let keys = path_keys(path);
    if keys.is_empty() {
        return Err(Error::new(format!("'{path}' is not a field path")));
    }
    let mut cur = v;
    for (i, k) in keys.iter().enumerate() {
        let last = i + 1 == keys.len();
        let so_far = keys[..=i].join(".");
        cur = match cur {
            Value::Object(m) => {
                if last {
                    m.insert(k.clone(), value);
                    return Ok(());
                }
                m.get_mut(k).ok_or_else(|| Error::new(format!("the material has no field '{so_far}'")))?
            }
            Value::Array(a) => {
                let idx: usize =
                    k.parse().map_err(|_| Error::new(format!("'{so_far}': '{k}' is not an index of a list")))?;
                let n = a.len();
                let slot = a
                    .get_mut(idx)
                    .ok_or_else(|| Error::new(format!("'{so_far}': index {idx} is past the end ({n} items)")))?;
                if last {
                    *slot = value;
                    return Ok(());
                }
                slot
            }
            _ => return Err(Error::new(format!("'{so_far}': the material's value there is not an object or list"))),
        };
    }
    unreachable!("the loop returns at the last key")
}

/// Compact text of a JSON value for labels.
pub fn value_label(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Number(n) => n.to_string(),
        other => other.to_string(),
    }
}

/// One material of a sweep.
#[derive(Clone, Debug)]
pub struct SweepCell {
    pub label: String,
    pub desc: MaterialDesc,
    pub bsdf: Bsdf,
}

/// The materials of a sweep, row by row, and the grid's shape.
#[derive(Clone, Debug)]
pub struct Sweep {
    pub cells: Vec<SweepCell>,
    pub cols: usize,
    pub rows: usize,
}

/// The materials of a sweep: one `Vary` gives a row, two give a grid (columns from the first,
/// rows from the second). Each variant is edited on the JSON description and validated by the
/// one material schema (relative file paths resolved against `base_dir`).
pub fn sweep_materials(base: &Value, varies: &[Vary], base_dir: Option<&std::path::Path>) -> Result<Sweep, Error> {
    let (cols_v, rows_v) = match varies {
        [a] => (a, None),
        [a, b] => (a, Some(b)),
        [] => return Err(Error::new("give at least one --vary FIELD=v1,v2,...")),
        _ => return Err(Error::new("give at most two --vary options (columns and rows)")),
    };
    let rows_n = rows_v.map_or(1, |r| r.values.len());
    let mut out = Vec::new();
    for r in 0..rows_n {
        for cv in &cols_v.values {
            let mut v = base.clone();
            set_field(&mut v, &cols_v.field, cv.clone())?;
            let mut label = format!("{}={}", cols_v.short_name(), value_label(cv));
            // Errors name the whole dotted path as the user wrote it, with the value.
            let mut which = format!("--vary {}={}", cols_v.field, value_label(cv));
            if let Some(rv) = rows_v {
                set_field(&mut v, &rv.field, rv.values[r].clone())?;
                label = format!("{label} {}={}", rv.short_name(), value_label(&rv.values[r]));
                which = format!("{which} with --vary {}={}", rv.field, value_label(&rv.values[r]));
            }
            let desc = MaterialDesc::from_value(v).map_err(|e| Error::new(format!("{which}: {e}")))?;
            let bsdf = desc.build_with_base(base_dir).map_err(|e| Error::new(format!("{which}: {e}")))?;
            out.push(SweepCell { label, desc, bsdf });
        }
    }
    Ok(Sweep { cells: out, cols: cols_v.values.len(), rows: rows_n })
}

/// Parse a light: `point:x,y,z:r,g,b` (a point light of that intensity) or `dir:x,y,z:r,g,b`
/// (a directional light, x,y,z pointing towards the light, of that irradiance). One number may
/// stand for a grey colour.
pub fn parse_light(s: &str) -> Result<Light, Error> {
    let parts: Vec<&str> = s.split(':').collect();
    let bad =
        || Error::new(format!("light '{s}' must be point:x,y,z:r,g,b or dir:x,y,z:r,g,b (for example point:5,5,5:40)"));
    if parts.len() != 3 {
        return Err(bad());
    }
    let pos = parse_numbers(parts[1], 3, s)?;
    let col = parse_numbers(parts[2], 0, s)?;
    let color = match col.as_slice() {
        [v] => Rgb::splat(*v),
        [r, g, b] => Rgb::new(*r, *g, *b),
        _ => return Err(bad()),
    };
    if color.min_component() < 0.0 {
        return Err(Error::new(format!("light '{s}': the colour must not be negative")));
    }
    let p = Vec3::new(pos[0], pos[1], pos[2]);
    match parts[0] {
        "point" => Ok(Light::Point { position: p, intensity: color }),
        "dir" | "directional" => {
            let d = brdfkit::geometry::try_normalize(p)
                .ok_or_else(|| Error::new(format!("light '{s}': the direction has zero length")))?;
            Ok(Light::Directional { direction: d, irradiance: color })
        }
        _ => Err(bad()),
    }
}

/// Parse comma-separated finite numbers; `n` > 0 requires exactly that many.
pub fn parse_numbers(text: &str, n: usize, whole: &str) -> Result<Vec<f64>, Error> {
    let v: Result<Vec<f64>, _> = text.split(',').map(|p| p.trim().parse::<f64>()).collect();
    let v = v.map_err(|_| Error::new(format!("'{whole}': '{text}' is not a list of numbers")))?;
    if v.iter().any(|x| !x.is_finite()) {
        return Err(Error::new(format!("'{whole}': '{text}' has a non-finite number")));
    }
    if n > 0 && v.len() != n {
        return Err(Error::new(format!("'{whole}': '{text}' must be {n} numbers")));
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_wrap_at_spaces_first() {
        let w = font::text_width("specular=0.1", 1);
        assert_eq!(wrap_label("exponent=5 specular=0.1", w, 1), vec!["exponent=5", "specular=0.1"]);
        assert_eq!(
            wrap_label("ashikhmin-shirley", font::text_width("ashikhmin-", 1), 1),
            vec!["ashikhmin-", "shirley"]
        );
        assert_eq!(wrap_label("short", 100, 1), vec!["short"]);
        let w = font::text_width("ashikhmin-", 2);
        assert_eq!(
            wrap_label_lines("ashikhmin-shirley-aluminium", w, 2, 3),
            vec!["ashikhmin-", "shirley-", "aluminium"]
        );
        assert_eq!(wrap_label("ashikhmin-shirley-aluminium", w, 2), vec!["ashikhmin-", "shirley-a~"]);
    }

    /// No gallery label is shortened at the gallery's default cell size.
    #[test]
    fn gallery_labels_fit_whole() {
        let cell = 160;
        for (name, _) in brdfkit::catalog::GALLERY {
            let lines = wrap_label_lines(name, cell - 6, label_scale(cell), 3);
            assert!(lines.iter().all(|l| !l.ends_with('~')), "{name}: {lines:?}");
            assert_eq!(lines.concat().replace(' ', ""), name.replace(' ', ""), "{name}: {lines:?}");
        }
    }

    #[test]
    fn vary_parsing_keeps_bracketed_values() {
        let v = Vary::parse("diffuse=[0.1,0.2,0.3],0.5,glass").unwrap();
        assert_eq!(v.values.len(), 3);
        assert_eq!(v.values[0], serde_json::json!([0.1, 0.2, 0.3]));
        assert_eq!(v.values[2], Value::String("glass".into()));
        assert_eq!(Vary::parse("distribution.alpha=0.1").unwrap().short_name(), "alpha");
        assert!(Vary::parse("alpha").is_err());
        assert!(Vary::parse("alpha=0.1,,0.2").is_err());
    }

    #[test]
    fn fields_are_set_by_path_and_validated() {
        let base: Value = serde_json::from_str(
            r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.2},"fresnel":{"type":"none"}}"#,
        )
        .unwrap();
        let s = sweep_materials(&base, &[Vary::parse("distribution.alpha=0.05,0.5").unwrap()], None).unwrap();
        assert_eq!((s.cols, s.rows, s.cells.len()), (2, 1, 2));
        assert_eq!(s.cells[0].label, "alpha=0.05");
        assert!(s.cells[1].desc.to_json().contains("0.5"));
        let e = sweep_materials(&base, &[Vary::parse("distribution.alpha=-1").unwrap()], None).unwrap_err();
        assert!(e.to_string().contains("distribution.alpha"), "{e}");
        let e = sweep_materials(&base, &[Vary::parse("nothing.here=1").unwrap()], None).unwrap_err();
        assert!(e.to_string().contains("no field 'nothing'"), "{e}");
        let mix: Value =
            serde_json::from_str(brdfkit::catalog::GALLERY.iter().find(|g| g.0 == "plastic-mix").unwrap().1).unwrap();
        let s = sweep_materials(&mix, &[Vary::parse("components[1].weight=0.1,0.6").unwrap()], None).unwrap();
        assert!(s.cells[1].desc.to_json().contains("0.6"));
    }

    #[test]
    fn lights_parse() {
        assert_eq!(
            parse_light("point:1,2,3:4").unwrap(),
            Light::Point { position: Vec3::new(1.0, 2.0, 3.0), intensity: Rgb::splat(4.0) }
        );
        match parse_light("dir:0,0,2:1,0.5,0").unwrap() {
            Light::Directional { direction, irradiance } => {
                assert_eq!(direction, Vec3::Z);
                assert_eq!(irradiance, Rgb::new(1.0, 0.5, 0.0));
            }
            l => panic!("{l:?}"),
        }
        for bad in ["point:1,2:3", "spot:1,2,3:1", "point:1,2,3:-1", "dir:0,0,0:1", "point:1,2,nan:1"] {
            assert!(parse_light(bad).is_err(), "{bad}");
        }
    }
}
