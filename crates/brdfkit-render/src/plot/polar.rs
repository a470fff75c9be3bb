//! A polar panel: curves of a value against the angle from the normal, as a half disc above the
//! horizon or, when a curve goes on below the surface (a material that transmits), a whole disc.
//! Ring values sit under the horizon line, apart from each other and from the angle labels; the
//! delta directions of specular lobes are drawn as arrows (`PolarFrame::arrow`).

use super::{Anchor, Canvas, Curve, GRID, INK, MUTED, Placer, fmt_value, nice_ceiling, runs};
use crate::font;
use std::f64::consts::PI;

/// Height of the title row.
const TITLE_H: f64 = 22.0;
/// The least gap between a ring value and another label, in pixels: a character's advance.
const RING_LABEL_GAP: f64 = crate::font::ADVANCE as f64;

/// Room between the title and the outer ring, for the angle label at 0 degrees.
const TOP: f64 = 20.0;
/// Room below the horizon line of a half disc, for the ring values.
const BOTTOM_HALF: f64 = 16.0;
/// Room below a whole disc, for the angle label at 180 degrees.
const BOTTOM_FULL: f64 = 20.0;
/// Room each side of the outer ring, for the angle labels at the horizon.
const SIDE: f64 = 34.0;

/// A polar panel: curves of value against the angle from the normal (-90 to 90 degrees above
/// the surface, drawn as a half disc; angles from 90 to 270 degrees, below the surface, make it
/// a whole disc), radius linear in the value or, with `log_decades`, logarithmic over that many
/// decades below the maximum. `marks` are (angle, label) spokes drawn dashed, such as the
/// incident and mirror directions. Gaps in a curve (non-finite values) break its line.
pub struct PolarPanel<'a> {
    pub title: &'a str,
    pub curves: &'a [Curve],
    pub marks: &'a [(f64, &'a str)],
    pub log_decades: Option<f64>,
    /// The value at the outer ring; the largest curve value when `None`.
    pub max: Option<f64>,
}

/// Where a drawn panel is: its centre and radius, whether it is a whole disc, and what labels
/// must keep clear of (the labels placed so far, the dashed spokes and arrows, the panel's box).
#[derive(Clone, Debug)]
pub struct PolarFrame {
    pub cx: f64,
    pub cy: f64,
    pub radius: f64,
    pub full: bool,
    placed: Placer,
    segments: Vec<[(f64, f64); 2]>,
    /// The angles of the arrows drawn so far.
    arrows: Vec<f64>,
    /// The panel's box below the title: x0, y0, x1, y1.
    bounds: [f64; 4],
}

/// Whether the segment `s` passes within `pad` pixels of the box `b`.
fn hits(s: &[(f64, f64); 2], b: [f64; 4], pad: f64) -> bool {
    let (a, e) = (s[0], s[1]);
    let n = ((e.0 - a.0).hypot(e.1 - a.1) / 1.5).ceil().max(1.0) as usize;
    (0..=n).any(|k| {
        let t = k as f64 / n as f64;
        let (x, y) = (a.0 + (e.0 - a.0) * t, a.1 + (e.1 - a.1) * t);
        x > b[0] - pad && x < b[2] + pad && y > b[1] - pad && y < b[3] + pad
    })
}

impl PolarFrame {
    /// The point at angle `theta` from the normal and distance `r` from the centre.
    pub fn at(&self, theta: f64, r: f64) -> (f64, f64) {
        (self.cx + r * theta.sin(), self.cy - r * theta.cos())
    }

    /// Whether a label box is inside the panel and clear of the labels placed so far.
    fn room(&self, b: [f64; 4]) -> bool {
        let [x0, y0, x1, y1] = self.bounds;
        b[0] >= x0 + 1.0 && b[2] <= x1 - 1.0 && b[1] >= y0 && b[3] <= y1 && !self.placed.collides(b, 1.0)
    }

    /// How many of the spokes, arrows and curve segments pass through a label box.
    fn crossings(&self, b: [f64; 4]) -> usize {
        self.segments.iter().filter(|s| hits(s, b, 2.0)).count()
    }

    /// Place a label in the first of `candidates` that has room and nothing through it, else in
    /// the one with room that the fewest lines cross, else in the first moved down past the
    /// labels in its way; returns the box (its left edge and top).
    fn place_first(&mut self, candidates: &[[f64; 4]]) -> [f64; 4] {
        let mut best: Option<([f64; 4], usize)> = None;
        for b in candidates.iter().copied().filter(|b| self.room(*b)) {
            let n = self.crossings(b);
            if n == 0 {
                best = Some((b, 0));
                break;
            }
            if best.is_none_or(|(_, m)| n < m) {
                best = Some((b, n));
            }
        }
        match best {
            Some((b, _)) => {
                self.placed.add(b);
                b
            }
            None => self.placed.place(candidates[0], (0.0, 11.0)),
        }
    }

    /// Boxes for `label` about the points at `fractions` of the radius along `theta`: beside the
    /// spoke (away from the normal, then towards it), above and below it (far enough for the
    /// spoke's slope across the label's width).
    fn candidates_along(&self, theta: f64, fractions: &[f64], label: &str) -> Vec<[f64; 4]> {
        let half = 0.5 * font::text_width(label, 1) as f64;
        let slope = (theta.cos() / theta.sin()).abs();
        let clear = (half * slope).min(40.0) + 4.0;
        let mut out = Vec::new();
        for &f in fractions {
            let (x, y) = self.at(theta, f * self.radius);
            let away = Placer::text_box(x + 8.0, y - 3.0, label, 1, Anchor::Start);
            let towards = Placer::text_box(x - 8.0, y - 3.0, label, 1, Anchor::End);
            let (first, second) = if theta.sin() < -1e-9 { (towards, away) } else { (away, towards) };
            out.extend([
                first,
                Placer::text_box(x, y - clear - 7.0, label, 1, Anchor::Middle),
                Placer::text_box(x, y + clear, label, 1, Anchor::Middle),
                second,
            ]);
        }
        out
    }

    /// The label of a dashed spoke at `theta`: at the rim, outside the disc where the curves
    /// are, or where there is no room there, beside the spoke inside the ring.
    fn mark_label(&mut self, theta: f64, label: &str) -> [f64; 4] {
        let (lx, ly) = self.at(theta, self.radius + 7.0);
        let side = theta.sin();
        let rim = if side.abs() <= 0.2 {
            Placer::text_box(lx + 16.0, ly - 3.5, label, 1, Anchor::Start)
        } else if side > 0.0 {
            Placer::text_box(lx + 2.0, ly - 3.5, label, 1, Anchor::Start)
        } else {
            Placer::text_box(lx - 2.0, ly - 3.5, label, 1, Anchor::End)
        };
        let mut c = vec![rim];
        c.extend(self.candidates_along(theta, &[0.9, 0.75, 0.6, 0.45], label));
        self.place_first(&c)
    }

    /// An arrow from the centre out along `theta`, to just inside the outer ring, with `label`
    /// beside it, clear of the other labels, spokes and arrows: a delta direction, where f is
    /// infinite and no curve can show it.
    pub fn arrow(&mut self, canvas: &mut Canvas, theta: f64, color: [u8; 3], label: &str) {
        // Arrows along the same direction stand side by side, 3.5 pixels apart.
        let k = self.arrows.iter().filter(|t| (**t - theta).abs() < 1e-6).count();
        self.arrows.push(theta);
        let shift = 3.5 * ((k + 1) / 2) as f64 * if k % 2 == 1 { 1.0 } else { -1.0 };
        let (nx, ny) = (theta.cos() * shift, theta.sin() * shift);
        let from = (self.cx + nx, self.cy + ny);
        let tip = self.at(theta, self.radius * 0.96);
        let tip = (tip.0 + nx, tip.1 + ny);
        canvas.polyline(vec![from, tip], color, 2.5, false);
        for side in [-1.0, 1.0] {
            let back = self.at(theta, self.radius * 0.96 - 13.0);
            let (dx, dy) = (back.0 + nx - tip.0, back.1 + ny - tip.1);
            let (s, c) = (side * 0.45f64).sin_cos();
            canvas.polyline(vec![tip, (tip.0 + dx * c - dy * s, tip.1 + dx * s + dy * c)], color, 2.5, false);
        }
        self.segments.push([from, tip]);
        let c = self.candidates_along(theta, &[0.7, 0.55, 0.85, 0.4, 0.3, 0.95], label);
        let b = self.place_first(&c);
        canvas.text(b[0], b[1], label, 1, color, Anchor::Start);
    }
}

impl PolarPanel<'_> {
    /// The largest finite value of the curves.
    pub fn data_max(&self) -> f64 {
        self.curves.iter().flat_map(|c| c.points.iter().map(|p| p.1)).filter(|v| v.is_finite()).fold(0.0, f64::max)
    }

    /// Whether a curve or a mark goes below the surface (an angle beyond 90 degrees either way),
    /// so that the panel is a whole disc.
    pub fn full_disc(&self) -> bool {
        let below = |t: f64| t.is_finite() && t.abs() > PI / 2.0 + 1e-9;
        self.curves.iter().any(|c| c.points.iter().any(|p| p.1.is_finite() && below(p.0)))
            || self.marks.iter().any(|m| below(m.0))
    }

    /// The radius of the outer ring in a panel `w` wide.
    pub fn radius_for(w: f64) -> f64 {
        (0.5 * w - SIDE).max(10.0)
    }

    /// The height a panel `w` wide needs: a half disc, or with `full` a whole one.
    pub fn height_for(w: f64, full: bool) -> f64 {
        let r = Self::radius_for(w);
        TITLE_H + TOP + r + if full { r + BOTTOM_FULL } else { BOTTOM_HALF }
    }

    /// Draw into `canvas` within the `w` x `h` box whose top-left corner is (`x0`, `y0`);
    /// returns where, for arrows.
    pub fn draw(&self, canvas: &mut Canvas, x0: f64, y0: f64, w: f64, h: f64) -> PolarFrame {
        let full = self.full_disc();
        let room = h - TITLE_H - TOP - if full { BOTTOM_FULL } else { BOTTOM_HALF };
        let radius = Self::radius_for(w).min(if full { 0.5 * room } else { room }).max(10.0);
        let (cx, cy) = (x0 + 0.5 * w, y0 + TITLE_H + TOP + radius);
        let bounds = [x0, y0 + TITLE_H, x0 + w, y0 + h];
        let mut frame = PolarFrame {
            cx,
            cy,
            radius,
            full,
            placed: Placer::default(),
            segments: Vec::new(),
            arrows: Vec::new(),
            bounds,
        };
        let vmax = self.max.unwrap_or_else(|| nice_ceiling(self.data_max()));
        let to_r = |v: f64| -> f64 {
            if !(v > 0.0) || !v.is_finite() {
                return 0.0;
            }
            match self.log_decades {
                None => (v / vmax).min(1.0) * radius,
                Some(dec) => ((v / vmax).log10() / dec + 1.0).clamp(0.0, 1.0) * radius,
            }
        };
        let title_scale = if font::text_width(self.title, 2) as f64 <= w - 10.0 { 2 } else { 1 };
        canvas.text(x0 + 0.5 * w, y0 + 4.0, self.title, title_scale, INK, Anchor::Middle);
        // Spokes every 30 degrees, labelled with the angle from the normal (signed: negative on
        // the mirror side; beyond 90 degrees below the surface).
        let spokes: Vec<i32> = if full { (-5..=6).collect() } else { (-3..=3).collect() };
        for &k in &spokes {
            let t = k as f64 * PI / 6.0;
            canvas.polyline(vec![(cx, cy), frame.at(t, radius)], GRID, 1.0, false);
            let (lx, ly) = frame.at(t, radius + 14.0);
            let label = format!("{}°", k * 30);
            frame.placed.add(Placer::text_box(lx, ly - 4.0, &label, 1, Anchor::Middle));
            canvas.text(lx, ly - 4.0, &label, 1, MUTED, Anchor::Middle);
        }
        // Rings, with their values under the horizon line on the right (outermost first; a value
        // that would touch one already written is left out).
        let rings: Vec<f64> = match self.log_decades {
            None => vec![1.0, 0.75, 0.5, 0.25].into_iter().map(|f| f * vmax).collect(),
            Some(dec) => (0..(dec.round() as i32).max(1)).map(|k| vmax / 10f64.powi(k)).collect(),
        };
        let (a0, a1) = if full { (-PI / 2.0, 1.5 * PI) } else { (-PI / 2.0, PI / 2.0) };
        let label_rings = self.data_max() > 0.0;
        for v in rings {
            let r = to_r(v);
            let pts: Vec<(f64, f64)> = (0..=180).map(|i| frame.at(a0 + (a1 - a0) * i as f64 / 180.0, r)).collect();
            canvas.polyline(pts, GRID, 1.0, false);
            let label = fmt_value(v);
            let b = Placer::text_box(cx + r, cy + 6.0, &label, 1, Anchor::Middle);
            // Apart from the labels on its line by at least a character's advance, so that two
            // values never read as one (2 pixels above and below, as for every label).
            let wide = [b[0] - RING_LABEL_GAP + 2.0, b[1], b[2] + RING_LABEL_GAP - 2.0, b[3]];
            if label_rings && !frame.placed.collides(wide, 2.0) {
                frame.placed.add(b);
                canvas.text(cx + r, cy + 6.0, &label, 1, [110, 110, 110], Anchor::Middle);
            }
        }
        canvas.polyline(vec![(cx - radius, cy), (cx + radius, cy)], INK, 1.5, false);
        frame.segments.push([(cx - radius, cy), (cx + radius, cy)]);
        // Marks: dashed spokes, labelled at the rim, outside the disc where the curves are (or,
        // where the panel's edge is too close, beside the spoke inside the ring); the curves, which
        // labels keep clear of as they do of spokes.
        for (t, _) in self.marks {
            canvas.polyline(vec![(cx, cy), frame.at(*t, radius)], [120, 120, 120], 1.2, true);
            frame.segments.push([(cx, cy), frame.at(*t, radius)]);
        }
        for c in self.curves {
            for run in runs(&c.points) {
                if run.iter().all(|p| !(p.1 > 0.0)) {
                    continue; // all at the centre: nothing to see
                }
                let pts: Vec<(f64, f64)> = run.iter().map(|&(t, v)| frame.at(t, to_r(v))).collect();
                frame.segments.extend(pts.windows(2).map(|w| [w[0], w[1]]));
                canvas.polyline(pts, c.color, 2.0, c.dashed);
            }
        }
        for (t, label) in self.marks {
            let b = frame.mark_label(*t, label);
            canvas.text(b[0], b[1], label, 1, MUTED, Anchor::Start);
        }
        frame
    }
}

#[cfg(test)]
mod tests {
    use super::super::{PALETTE, lobe_curve};
    use super::*;
    use brdfkit::Bsdf;
    use brdfkit::material::MaterialDesc;

    fn bsdf(json: &str) -> Bsdf {
        MaterialDesc::from_json_str(json).unwrap().build().unwrap()
    }

    fn curve(b: &Bsdf, i: usize) -> Curve {
        Curve {
            label: format!("m{i}"),
            color: PALETTE[i],
            points: lobe_curve(b, 45f64.to_radians(), false, false, 360),
            dashed: false,
        }
    }

    /// The rows of the raster that hold pixels of `color`, above and below `cy`.
    fn halves(r: &super::super::Raster, color: [u8; 3], cy: f64) -> (usize, usize) {
        let (mut above, mut below) = (0, 0);
        for y in 0..r.height {
            for x in 0..r.width {
                if r.get(x, y) == color {
                    if (y as f64) < cy - 2.0 {
                        above += 1
                    } else if (y as f64) > cy + 2.0 {
                        below += 1
                    }
                }
            }
        }
        (above, below)
    }

    #[test]
    fn rough_glass_fills_the_lower_half_and_a_conductor_does_not() {
        let glass = bsdf(r#"{"type":"rough-dielectric","eta":1.5,"distribution":{"type":"ggx","alpha":0.2}}"#);
        let gold = bsdf(
            r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.2},"fresnel":{"type":"conductor","material":"Au"}}"#,
        );
        let curves = [curve(&glass, 0)];
        let panel = PolarPanel { title: "t", curves: &curves, marks: &[], log_decades: Some(3.0), max: None };
        assert!(panel.full_disc());
        let h = PolarPanel::height_for(400.0, true);
        let mut c = Canvas::new(400, h as usize);
        let frame = panel.draw(&mut c, 0.0, 0.0, 400.0, h);
        assert!(frame.full && frame.cy + frame.radius < h);
        let (above, below) = halves(&c.to_raster(), PALETTE[0], frame.cy);
        assert!(above > 50 && below > 50, "glass: {above} above, {below} below");

        let curves = [curve(&gold, 1)];
        let panel = PolarPanel { title: "t", curves: &curves, marks: &[], log_decades: Some(3.0), max: None };
        assert!(!panel.full_disc());
        let h = PolarPanel::height_for(400.0, false);
        assert!(h < 0.6 * PolarPanel::height_for(400.0, true), "a half disc needs about half the height");
        let mut c = Canvas::new(400, h as usize);
        let frame = panel.draw(&mut c, 0.0, 0.0, 400.0, h);
        assert!(!frame.full);
        let (above, below) = halves(&c.to_raster(), PALETTE[1], frame.cy);
        assert!(above > 50 && below == 0, "gold: {above} above, {below} below");
    }

    #[test]
    fn ring_values_keep_apart_from_each_other_and_the_angle_labels() {
        let b = bsdf(r#"{"type":"lambertian","reflectance":0.5}"#);
        let curves = [curve(&b, 0)];
        // Twelve decades in a small panel: rings 10 pixels apart, too close for every value.
        let panel = PolarPanel { title: "t", curves: &curves, marks: &[], log_decades: Some(12.0), max: None };
        let mut c = Canvas::new(300, 200);
        let frame = panel.draw(&mut c, 0.0, 0.0, 300.0, 200.0);
        let b = &frame.placed.boxes;
        for (i, p) in b.iter().enumerate() {
            for q in &b[i + 1..] {
                let overlap = p[0] < q[2] && q[0] < p[2] && p[1] < q[3] && q[1] < p[3];
                assert!(!overlap, "labels {p:?} and {q:?} overlap");
            }
        }
        // Ring values on one line keep a character's advance between them (closer, "0.002" and
        // "0.02" read as "0.0020.02").
        let on_line: Vec<&[f64; 4]> = b.iter().filter(|p| (p[1] - b.last().unwrap()[1]).abs() < 0.5).collect();
        for (i, p) in on_line.iter().enumerate() {
            for q in &on_line[i + 1..] {
                let gap = (q[0] - p[2]).max(p[0] - q[2]);
                assert!(gap >= RING_LABEL_GAP, "ring values {p:?} and {q:?} only {gap} apart");
            }
        }
        let rings = c.to_svg().matches(r##"fill="#6E6E6E""##).count();
        assert!((2..12).contains(&rings), "some ring values are left out: {rings}");
    }

    #[test]
    fn arrows_mark_directions_and_their_labels_stack() {
        let curves: [Curve; 0] = [];
        let panel = PolarPanel { title: "t", curves: &curves, marks: &[], log_decades: None, max: Some(1.0) };
        let mut c = Canvas::new(300, 200);
        let mut frame = panel.draw(&mut c, 0.0, 0.0, 300.0, 200.0);
        frame.arrow(&mut c, -PI / 4.0, PALETTE[3], "reflected 97%");
        frame.arrow(&mut c, -PI / 4.0, PALETTE[4], "reflected 5%");
        let r = c.to_raster();
        // Along the arrow, at half the radius.
        let (x, y) = frame.at(-PI / 4.0, 0.5 * frame.radius);
        let near = |color: [u8; 3]| {
            (-4i64..=4)
                .any(|dy| (-4i64..=4).any(|dx| r.get((x as i64 + dx) as usize, (y as i64 + dy) as usize) == color))
        };
        assert!(near(PALETTE[3]) && near(PALETTE[4]), "both arrows along their direction, side by side");
        // Both labels are written, apart, and clear of the arrows and the horizon line.
        let svg = c.to_svg();
        assert!(svg.contains(">\nreflected 97%\n<") && svg.contains(">\nreflected 5%\n<"));
        let b = &frame.placed.boxes;
        let labels = &b[b.len() - 2..];
        let [p, q] = [labels[0], labels[1]];
        assert!(!(p[0] < q[2] && q[0] < p[2] && p[1] < q[3] && q[1] < p[3]), "{p:?} {q:?}");
        for l in labels {
            assert!(frame.segments.iter().all(|s| !hits(s, *l, 1.0)), "label {l:?} on an arrow");
        }
    }
}
