//! What the pictures of plot, slice and albedo --plot show, read back from their pixels: the
//! transmission lobe below the surface, arrows for delta lobes, the slice's colour bar and
//! scale, and the albedo's error bars and transport mode.

use brdfkit_render::image::decode_png_rgb8;
use std::path::Path;

mod common;
use common::*;

/// A decoded PNG.
struct Png {
    w: usize,
    h: usize,
    rgb: Vec<u8>,
}

impl Png {
    fn read(path: &Path) -> Png {
        let (w, h, rgb) = decode_png_rgb8(&std::fs::read(path).unwrap()).unwrap();
        Png { w, h, rgb }
    }

    fn get(&self, x: usize, y: usize) -> [u8; 3] {
        let i = 3 * (y * self.w + x);
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }

    /// The pixels of exactly `color`, as (x, y).
    fn find(&self, color: [u8; 3]) -> Vec<(usize, usize)> {
        let mut v = Vec::new();
        for y in 0..self.h {
            for x in 0..self.w {
                if self.get(x, y) == color {
                    v.push((x, y));
                }
            }
        }
        v
    }

    /// The pixels of exactly `color` in a polar plot's panels, above the legend and the notes
    /// (the last 50 rows).
    fn find_in_panels(&self, color: [u8; 3]) -> Vec<(usize, usize)> {
        self.find(color).into_iter().filter(|p| p.1 + 50 < self.h).collect()
    }

    /// The row of a polar plot's horizon: the one with the most dark pixels (the axis line
    /// across the whole disc).
    fn horizon(&self) -> usize {
        (0..self.h).max_by_key(|&y| (0..self.w).filter(|&x| self.get(x, y).iter().all(|c| *c < 90)).count()).unwrap()
    }
}

fn luma(c: [u8; 3]) -> f64 {
    0.2126 * c[0] as f64 + 0.7152 * c[1] as f64 + 0.0722 * c[2] as f64
}

/// The first curve's colour (PALETTE[0]).
const BLUE: [u8; 3] = [31, 119, 180];

/// Whether the SVG has a text element whose content is `text` (plotters writes the content on
/// its own line).
fn svg_has_text(svg: &str, text: &str) -> bool {
    svg.contains(&format!(">\n{text}\n</text>"))
}

/// The y attribute of the SVG text element whose content is `text`.
fn svg_text_y(svg: &str, text: &str) -> f64 {
    let i = svg.find(&format!(">\n{text}\n</text>")).unwrap_or_else(|| panic!("no text '{text}'"));
    let line = &svg[svg[..i].rfind('\n').unwrap()..i];
    let y = line.split("y=\"").nth(1).unwrap();
    y[..y.find('"').unwrap()].parse().unwrap()
}

#[test]
fn rough_glass_draws_its_transmission_below_and_a_conductor_nothing_there() {
    let d = temp_dir("lower");
    let (glass, gold) = (d.join("glass.png"), d.join("gold.png"));
    ok(&brdfkit(&["plot", "rough-glass", "--theta-i", "45", "--log", "--out", s(&glass)]));
    ok(&brdfkit(&["plot", "ggx-gold", "--theta-i", "45", "--log", "--out", s(&gold), "--out", s(&d.join("gold.svg"))]));
    let g = Png::read(&glass);
    let y0 = g.horizon();
    let px = g.find_in_panels(BLUE);
    let below = px.iter().filter(|p| p.1 > y0 + 3).count();
    let above = px.iter().filter(|p| p.1 + 3 < y0).count();
    // Rough glass transmits most of the light: a small reflection lobe, a large one below.
    assert!(below > 300 && above > 50, "rough glass: {above} curve pixels above, {below} below the horizon");
    let c = Png::read(&gold);
    let y0c = c.horizon();
    let px = c.find_in_panels(BLUE);
    let below = px.iter().filter(|p| p.1 > y0c + 3).count();
    assert!(px.len() > 200 && below == 0, "gold: {} curve pixels, {below} below the horizon", px.len());
    assert!(c.h < g.h * 2 / 3, "no empty lower half for a conductor: {} against {}", c.h, g.h);
    assert_eq!(c.w, 560);
    // The legend and the notes are under the disc, not on it.
    let svg = std::fs::read_to_string(d.join("gold.svg")).unwrap();
    assert!(svg_text_y(&svg, "ggx-gold") > y0c as f64 + 10.0);
    assert!(svg.contains("logarithmic over 3 decades"), "the scale is said");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn delta_only_materials_warn_and_are_marked_with_arrows() {
    let d = temp_dir("delta");
    let (png, svg) = (d.join("m.png"), d.join("m.svg"));
    let o = brdfkit(&["plot", "mirror-silver", "--theta-i", "30", "--out", s(&png), "--out", s(&svg)]);
    ok(&o);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        err.trim_end(),
        "warning: mirror-silver is delta-only (specular): f has no lobe to plot; its directions are marked"
    );
    let p = Png::read(&png);
    let arrow = p.find_in_panels(BLUE);
    assert!(arrow.len() > 150, "the mirror direction is drawn: {} pixels", arrow.len());
    // At 30° the mirror direction is up and to the left (the light is on the right).
    let y0 = p.horizon();
    let cx = p.w / 2;
    assert!(arrow.iter().all(|q| q.1 < y0 + 2), "nothing below the horizon");
    assert!(p.h < y0 + 100, "no lower half for a mirror: horizon at {y0} of {}", p.h);
    assert!(arrow.iter().filter(|q| q.0 < cx).count() > 9 * arrow.iter().filter(|q| q.0 > cx + 2).count());
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("reflected 9") && text.contains("arrows: delta"), "share of the power and a note");
    // Quiet: the same picture, nothing on stderr.
    let o = brdfkit(&["plot", "mirror-silver", "--theta-i", "30", "-q", "--out", s(&d.join("q.png"))]);
    ok(&o);
    assert!(o.stderr.is_empty(), "{}", String::from_utf8_lossy(&o.stderr));
    // Smooth glass: two arrows, the refracted one below the surface.
    let o = brdfkit(&["plot", "glass", "--out", s(&png), "--out", s(&svg)]);
    ok(&o);
    assert!(String::from_utf8_lossy(&o.stderr).contains("glass is delta-only"));
    let p = Png::read(&png);
    let y0 = p.horizon();
    let arrow = p.find_in_panels(BLUE);
    assert!(arrow.iter().filter(|q| q.1 > y0 + 3).count() > 100, "the refracted direction is marked below");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("refracted 9") && text.contains("reflected 5"), "shares of 1 - F and F at 45°");
    // A diffuse base with a thin mirror coat: a lobe, so no warning, and an arrow for the coat.
    let o = brdfkit(&["plot", "varnish-mix", "--out", s(&svg)]);
    ok(&o);
    assert!(o.stderr.is_empty());
    assert!(std::fs::read_to_string(&svg).unwrap().contains("reflected "));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn plot_refuses_more_labels_than_materials_and_angles_out_of_range() {
    let d = temp_dir("labels");
    let out = d.join("p.svg");
    let o = brdfkit(&["plot", "ggx-gold", "lambertian", "--labels", "a,b,c", "--out", s(&out)]);
    one_line_error(&o, "3 labels for 2 materials");
    assert!(!out.exists());
    // Fewer labels than materials: the rest keep their names.
    ok(&brdfkit(&["plot", "ggx-gold", "lambertian", "--labels", "gold", "--out", s(&out)]));
    let svg = std::fs::read_to_string(&out).unwrap();
    assert!(svg_has_text(&svg, "gold") && svg_has_text(&svg, "lambertian"));
    std::fs::remove_file(&out).unwrap();
    one_line_error(&brdfkit(&["plot", "ggx-gold", "--theta-i", "-5", "--out", s(&out)]), "in [0, 90)");
    one_line_error(&brdfkit(&["plot", "ggx-gold", "--theta-i", "90", "--out", s(&out)]), "in [0, 90)");
    one_line_error(&brdfkit(&["plot", "ggx-gold", "--log", "-1", "--out", s(&out)]), "in [0, 12]");
    assert!(!out.exists());
    std::fs::remove_dir_all(&d).unwrap();
}

/// The column of the slice's colour bar: right of the image, the one with the most distinct
/// colours; its longest run of pixels that are not background, top to bottom.
fn colour_bar(p: &Png, size: usize) -> Vec<[u8; 3]> {
    let x = (size..p.w)
        .max_by_key(|&x| {
            let mut c: Vec<[u8; 3]> = (0..p.h).map(|y| p.get(x, y)).collect();
            c.sort();
            c.dedup();
            c.len()
        })
        .unwrap();
    let column: Vec<[u8; 3]> = (0..p.h).map(|y| p.get(x, y)).collect();
    column.split(|c| *c == [24, 24, 24]).max_by_key(|run| run.len()).unwrap().to_vec()
}

#[test]
fn slice_has_a_colour_bar_that_runs_dark_to_light() {
    let d = temp_dir("bar");
    let out = d.join("s.png");
    let size = 128;
    for scale in [&[][..], &["--log"][..]] {
        let mut args = vec!["slice", "ggx-gold", "--size", "128", "--colormap", "grey", "--out", s(&out)];
        args.extend_from_slice(scale);
        ok(&brdfkit(&args));
        let p = Png::read(&out);
        assert!(p.w >= size + 44 + 60, "room for the bar and its values: {} wide", p.w);
        let bar = colour_bar(&p, size + 44);
        assert!(bar.len() >= size - 2, "{scale:?}: the bar is as tall as the image: {}", bar.len());
        let l: Vec<f64> = bar.iter().map(|c| luma(*c)).collect();
        assert!(l.windows(2).all(|w| w[1] <= w[0]), "{scale:?}: not monotonic: {l:?}");
        assert!(l[0] > 245.0 && *l.last().unwrap() < 10.0, "{scale:?}: from white to black: {l:?}");
        assert!(bar.iter().all(|c| c[0] == c[1] && c[1] == c[2]), "grey");
    }
    // A false-colour map: viridis runs from purple to yellow.
    ok(&brdfkit(&["slice", "ggx-gold", "--size", "128", "--colormap", "viridis", "--out", s(&out)]));
    let bar = colour_bar(&Png::read(&out), size + 44);
    let (top, bottom) = (bar[0], *bar.last().unwrap());
    assert!(top[0] > 200 && top[1] > 200 && top[2] < 80, "yellow at the top: {top:?}");
    assert!(bottom[2] > bottom[1] && bottom[0] > bottom[1], "purple at the bottom: {bottom:?}");
    std::fs::remove_dir_all(&d).unwrap();
}

/// The fraction of the pixels of a slice picture with a channel at 255, over the slice's area.
fn saturated(p: &Png, size: usize) -> f64 {
    let n = p.rgb.chunks_exact(3).filter(|c| c.contains(&255)).count();
    n as f64 / (size * size) as f64
}

#[test]
fn slice_scales_to_its_values_by_default_and_log_and_exposure_change_it() {
    let d = temp_dir("scale");
    let (auto, ev0, log) = (d.join("auto.png"), d.join("ev0.png"), d.join("log.png"));
    ok(&brdfkit(&["slice", "ggx-gold", "--size", "128", "--out", s(&auto)]));
    ok(&brdfkit(&["slice", "ggx-gold", "--size", "128", "--exposure", "0", "--out", s(&ev0)]));
    ok(&brdfkit(&["slice", "ggx-gold", "--size", "128", "--log", "4", "--out", s(&log)]));
    let (a, e, l) = (Png::read(&auto), Png::read(&ev0), Png::read(&log));
    let (sa, se) = (saturated(&a, 128), saturated(&e, 128));
    assert!(sa < 0.005, "default scale: {:.2}% of the slice saturated", 100.0 * sa);
    assert!(se > 0.05, "--exposure 0 (f = 1 at the top) saturates the peak: {:.2}%", 100.0 * se);
    // The logarithmic scale lifts the dark values: a different, brighter picture.
    let (w, h) = (a.w.min(l.w), a.h.min(l.h));
    let (mut differ, mut la, mut ll) = (0, 0.0, 0.0);
    for y in 34..34 + 128 {
        for x in 44..44 + 128 {
            let (pa, pl) = (a.get(x, y), l.get(x, y));
            differ += (pa != pl) as usize;
            la += luma(pa);
            ll += luma(pl);
        }
    }
    assert!(w > 44 + 128 && h > 34 + 128);
    assert!(differ > 128 * 128 / 2, "--log changes most pixels: {differ}");
    assert!(ll > la * 1.2, "and brightens the slice: mean {} against {}", ll / 16384.0, la / 16384.0);
    // EXR holds f: the picture's options are refused there.
    let exr = d.join("s.exr");
    one_line_error(&brdfkit(&["slice", "ggx-gold", "--log", "--out", s(&exr)]), "--log applies to PNG output only");
    one_line_error(
        &brdfkit(&["slice", "ggx-gold", "--colormap", "inferno", "--out", s(&exr)]),
        "--colormap applies to PNG output only",
    );
    one_line_error(
        &brdfkit(&["slice", "ggx-gold", "--log", "--tonemap", "aces", "--out", s(&auto)]),
        "--tonemap applies to the linear scale only",
    );
    one_line_error(&brdfkit(&["slice", "ggx-gold", "--size", "4", "--out", s(&auto)]), "in [8, 4096]");
    one_line_error(&brdfkit(&["slice", "ggx-gold", "--colormap", "jet", "--out", s(&auto)]), "jet");
    assert!(!exr.exists());
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn albedo_plot_shows_error_bars_and_the_transport_mode() {
    let d = temp_dir("albedo");
    let red = [214, 39, 40];
    let count = |samples: &str, out: &Path| {
        ok(&brdfkit(&["albedo", "ggx-gold", "--steps", "9", "--samples", samples, "--plot", s(out)]));
        Png::read(out).find(red).len()
    };
    let few = count("40", &d.join("few.png"));
    let many = count("200000", &d.join("many.png"));
    assert!(few > many + 150, "error bars with 40 samples: {few} red pixels, with 200000: {many}");
    for mode in ["radiance", "importance"] {
        let svg = d.join(format!("{mode}.svg"));
        ok(&brdfkit(&["albedo", "rough-glass", "--steps", "4", "--samples", "500", "--mode", mode, "--plot", s(&svg)]));
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.contains(&format!("transport mode: {mode}")), "{mode}");
        assert!(text.contains("+-2 standard errors") && text.contains("500 samples per direction"));
    }
    std::fs::remove_dir_all(&d).unwrap();
}
