//! `brdfkit plot MATERIAL [MATERIAL...] --theta-i DEG`: polar plots of the lobes in the plane of
//! incidence (and, with `--perpendicular`, across it), materials overlaid, as SVG or PNG; the
//! transmission lobe below the surface for materials that transmit, and the directions of delta
//! lobes as arrows. Also the rho(theta_o) plot of `brdfkit albedo --plot`.

use crate::common;
use anyhow::{Result, anyhow};
use brdfkit::{Rgb, TransportMode};
use brdfkit_render::plot::{
    Anchor, Canvas, Curve, ErrorBars, LobeCut, PALETTE, PolarPanel, XyExtras, XyPlot, delta_lobes, delta_only,
    legend_rows, nice_ceiling,
};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
#[command(after_help = "The upper half of each panel is reflection (wo above the surface); materials that transmit \
    also fill the lower half (wo below the surface, theta_o from 90 to 180 degrees). Delta lobes (mirrors, smooth \
    glass) have no finite f: their directions are drawn as arrows labelled with the share of the incident power \
    they carry, and a material made only of them is warned about on stderr.")]
pub struct Args {
    /// Materials: built-in names (brdfkit list --materials), .json/.toml files or inline JSON,
    /// overlaid in one plot
    #[arg(required = true)]
    materials: Vec<String>,
    /// Incident polar angle in degrees, in [0, 90)
    #[arg(long, default_value_t = 45.0, value_parser = theta_i_degrees, allow_negative_numbers = true)]
    theta_i: f64,
    /// Add a second panel: the plane through the mirror direction, across the plane of incidence
    /// (below the surface: through the peak of the transmission lobe)
    #[arg(long)]
    perpendicular: bool,
    /// Plot f |cos theta_o| (the scattered radiance under a collimated light) instead of f
    #[arg(long)]
    cosine: bool,
    /// Logarithmic radius over DECADES decades below the outer ring (3 when given without a
    /// number; 0, the default, is linear)
    #[arg(
        long,
        value_name = "DECADES",
        default_value_t = 0.0,
        num_args = 0..=1,
        default_missing_value = "3",
        value_parser = crate::args::real(0.0, 12.0),
        allow_negative_numbers = true
    )]
    log: f64,
    /// Labels of the materials, comma separated, at most one a material (default: the names,
    /// file names or model names)
    #[arg(long)]
    labels: Option<String>,
    /// Output files, .svg or .png; repeat for both
    #[arg(long, required = true)]
    out: Vec<PathBuf>,
    /// No warnings on stderr
    #[arg(long, short)]
    quiet: bool,
}

/// `--theta-i`: a number of degrees in [0, 90).
fn theta_i_degrees(s: &str) -> Result<f64, String> {
    let msg = || "must be a number of degrees in [0, 90)".to_string();
    let v = crate::args::real(0.0, 90.0)(s).map_err(|_| msg())?;
    if v < 90.0 { Ok(v) } else { Err(msg()) }
}

/// A short label for a material argument: the file stem, or the model name of inline JSON.
pub fn material_label(arg: &str, type_name: &str) -> String {
    if arg.trim_start().starts_with('{') {
        type_name.to_string()
    } else {
        Path::new(arg).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| arg.to_string())
    }
}

/// A share of the power as a percentage: "95%", "4.8%", "0.05%".
fn percent(share: f64) -> String {
    let p = 100.0 * share;
    if p >= 9.95 {
        format!("{p:.0}%")
    } else if p >= 0.095 {
        format!("{p:.1}%")
    } else {
        format!("{p:.2}%")
    }
}

/// An arrow for a delta direction: angle, colour, label.
struct Arrow {
    theta: f64,
    color: [u8; 3],
    label: String,
}

pub fn run(a: Args) -> Result<()> {
    let inputs: Vec<std::path::PathBuf> = a.materials.iter().flat_map(|m| common::material_inputs(m)).collect();
    for o in &a.out {
        super::render::check_output(o, &["svg", "png"], &inputs)?;
    }
    let labels: Vec<String> =
        a.labels.as_deref().map(|l| l.split(',').map(|s| s.trim().to_string()).collect()).unwrap_or_default();
    if labels.len() > a.materials.len() {
        return Err(anyhow!(
            "--labels gives {} labels for {} material{}: at most one label a material",
            labels.len(),
            a.materials.len(),
            if a.materials.len() == 1 { "" } else { "s" }
        ));
    }
    // Every material loads before anything is said or written.
    let mut loaded = Vec::with_capacity(a.materials.len());
    for m in &a.materials {
        loaded.push(common::material(m)?);
    }
    let theta_i = a.theta_i.to_radians();
    let mut planes = vec![(false, "plane of incidence")];
    if a.perpendicular {
        planes.push((true, "across, at the mirror"));
    }
    let mut panels: Vec<Vec<Curve>> = vec![Vec::new(); planes.len()];
    let mut arrows: Vec<Vec<Arrow>> = planes.iter().map(|_| Vec::new()).collect();
    let mut below = false;
    for (i, (m, (lm, bsdf))) in a.materials.iter().zip(&loaded).enumerate() {
        if delta_only(bsdf) && !a.quiet {
            eprintln!("warning: {m} is delta-only (specular): f has no lobe to plot; its directions are marked");
        }
        let label = match labels.get(i).filter(|l| !l.is_empty()) {
            Some(l) => l.clone(),
            None => material_label(m, lm.desc.type_name()),
        };
        let color = PALETTE[i % PALETTE.len()];
        let deltas = delta_lobes(bsdf, theta_i);
        for (p, (across, _)) in planes.iter().enumerate() {
            let cut = LobeCut::new(bsdf, theta_i, *across);
            below |= cut.below();
            panels[p].push(Curve {
                label: label.clone(),
                color,
                points: cut.curve(bsdf, a.cosine, 360),
                dashed: i >= PALETTE.len(),
            });
            for d in &deltas {
                if let Some(theta) = cut.angle_of(d.wo) {
                    let what = if d.transmission { "refracted" } else { "reflected" };
                    arrows[p].push(Arrow { theta, color, label: format!("{what} {}", percent(d.share)) });
                }
            }
        }
    }
    // One scale for both panels, so that they compare.
    let vmax = nice_ceiling(
        panels
            .iter()
            .flatten()
            .flat_map(|c| c.points.iter().map(|p| p.1))
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max),
    );
    let quantity = if a.cosine { "f |cos theta_o|" } else { "f" };
    let mut notes = vec![match a.log > 0.0 {
        true => format!("radius: {quantity}, logarithmic over {} decades below the outer ring", a.log),
        false => format!("radius: {quantity}, linear"),
    }];
    if below {
        notes[0].push_str("; lower half: transmission, wo below the surface");
    }
    if arrows.iter().any(|v| !v.is_empty()) {
        notes.push("arrows: delta (specular) directions, with the share of the incident power they carry".into());
    }
    let pw = 560.0;
    let ph = PolarPanel::height_for(pw, below);
    let width = pw * planes.len() as f64;
    let legend_h = legend_rows(&mut Canvas::new(1, 1), 0.0, 0.0, width - 40.0, &panels[0]);
    let height = ph + 6.0 + legend_h + 4.0 + 12.0 * notes.len() as f64 + 4.0;
    let mut canvas = Canvas::new(width as usize, height.ceil() as usize);
    let marks_in = [(theta_i, "light"), (-theta_i, "mirror")];
    let marks_across: &[(f64, &str)] =
        if below { &[(0.0, "mirror"), (PI, "transmission peak")] } else { &[(0.0, "mirror")] };
    for (p, (across, name)) in planes.iter().enumerate() {
        let title = format!("{quantity}, theta_i = {}°, {name}", a.theta_i);
        let panel = PolarPanel {
            title: &title,
            curves: &panels[p],
            marks: if *across { marks_across } else { &marks_in },
            log_decades: if a.log > 0.0 { Some(a.log) } else { None },
            max: Some(vmax),
        };
        let mut frame = panel.draw(&mut canvas, pw * p as f64, 0.0, pw, ph);
        for arrow in &arrows[p] {
            frame.arrow(&mut canvas, arrow.theta, arrow.color, &arrow.label);
        }
    }
    legend_rows(&mut canvas, 20.0, ph + 6.0, width - 40.0, &panels[0]);
    for (k, n) in notes.iter().enumerate() {
        canvas.text(20.0, ph + 6.0 + legend_h + 4.0 + 12.0 * k as f64, n, 1, [90, 90, 90], Anchor::Start);
    }
    for o in &a.out {
        canvas.save(o).map_err(|e| anyhow!("{e}"))?;
    }
    Ok(())
}

/// The plot of `brdfkit albedo --plot`: rho against theta_o per channel with error bars of +-2
/// standard errors, the material's label as the title, and a caption that says the transport
/// mode and the number of samples.
pub fn albedo_plot(
    rows: &[(f64, Rgb, Rgb)],
    title: &str,
    mode: TransportMode,
    samples: usize,
    out: &Path,
) -> Result<()> {
    super::render::check_output(out, &["svg", "png"], &[])?;
    let names = ["red", "green", "blue"];
    let colors = [[214, 39, 40], [44, 160, 44], [31, 119, 180]];
    let curves: Vec<Curve> = (0..3)
        .map(|c| Curve {
            label: format!("rho {}", names[c]),
            color: colors[c],
            points: rows.iter().map(|(t, m, _)| (*t, m[c])).collect(),
            dashed: false,
        })
        .collect();
    // The channels' bars side by side, so that equal channels do not hide each other.
    let bars: Vec<ErrorBars> = (0..3)
        .map(|c| ErrorBars {
            color: colors[c],
            points: rows.iter().map(|(t, m, e)| (*t, m[c] - 2.0 * e[c], m[c] + 2.0 * e[c])).collect(),
            offset: 3.0 * (c as f64 - 1.0),
        })
        .collect();
    let ymax = rows.iter().map(|(_, m, e)| (0..3).map(|c| m[c] + 2.0 * e[c]).fold(0.0, f64::max)).fold(0.0, f64::max);
    let y1 = if ymax <= 1.0 { 1.0 } else { ((ymax * 10.0).ceil() / 10.0).min(nice_ceiling(ymax)) };
    let mode_name = match mode {
        TransportMode::Radiance => "radiance",
        TransportMode::Importance => "importance",
    };
    let caption = [
        format!("transport mode: {mode_name} (--mode {mode_name})"),
        format!("bars: +-2 standard errors, {samples} samples per direction"),
    ];
    let plot = XyPlot {
        title,
        x_label: "theta_o (degrees)",
        y_label: "rho(theta_o)",
        x_range: (0.0, 90.0),
        y_range: Some((0.0, y1)),
        x_ticks: &[0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0],
        curves: &curves,
    };
    let extras = XyExtras { error_bars: &bars, legend_below: true, caption: &caption };
    plot.draw_with(640, 460, &extras).save(out).map_err(|e| anyhow!("{e}"))
}
