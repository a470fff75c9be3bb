//! `brdfkit plot MATERIAL [MATERIAL...] --theta-i DEG`: polar plots of the lobes in the plane of
//! incidence (and, with `--perpendicular`, across it), materials overlaid, as SVG or PNG. Also
//! the rho(theta_o) plot of `brdfkit albedo --plot`.

use crate::common;
use anyhow::{Result, anyhow};
use brdfkit::Rgb;
use brdfkit_render::plot::{Canvas, Curve, PALETTE, PolarPanel, XyPlot, legend, lobe_curve, nice_ceiling};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// Materials: .json/.toml files or inline JSON, overlaid in one plot
    #[arg(required = true)]
    materials: Vec<String>,
    /// Incident polar angle in degrees, [0, 90)
    #[arg(long, default_value_t = 45.0, allow_hyphen_values = true)]
    theta_i: f64,
    /// Add a second panel: the plane through the mirror direction, across the plane of incidence
    #[arg(long)]
    perpendicular: bool,
    /// Plot f cos(theta_o) (the reflected radiance under a collimated light) instead of f
    #[arg(long)]
    cosine: bool,
    /// Logarithmic radius over this many decades below the maximum (0 = linear)
    #[arg(long, default_value_t = 0.0)]
    log: f64,
    /// Labels of the materials, comma separated (default: file names or model names)
    #[arg(long)]
    labels: Option<String>,
    /// Output files, .svg or .png; repeat for both
    #[arg(long, required = true)]
    out: Vec<PathBuf>,
    /// Accepted by every command; this one writes nothing on stderr but errors
    #[arg(long, short)]
    #[allow(dead_code)]
    quiet: bool,
}

/// A short label for a material argument: the file stem, or the model name of inline JSON.
pub fn material_label(arg: &str, type_name: &str) -> String {
    if arg.trim_start().starts_with('{') {
        type_name.to_string()
    } else {
        Path::new(arg).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| arg.to_string())
    }
}

pub fn run(a: Args) -> Result<()> {
    if !(0.0..90.0).contains(&a.theta_i) {
        return Err(anyhow!("--theta-i must be in [0, 90) degrees, got {}", a.theta_i));
    }
    if !(0.0..=12.0).contains(&a.log) {
        return Err(anyhow!("--log must be a number of decades in [0, 12], got {}", a.log));
    }
    for o in &a.out {
        super::render::check_output(o, &["svg", "png"])?;
    }
    let labels: Vec<String> =
        a.labels.as_deref().map(|l| l.split(',').map(|s| s.trim().to_string()).collect()).unwrap_or_default();
    let theta_i = a.theta_i.to_radians();
    let mut planes = vec![(false, "plane of incidence")];
    if a.perpendicular {
        planes.push((true, "across, at the mirror"));
    }
    let mut panels: Vec<Vec<Curve>> = vec![Vec::new(); planes.len()];
    for (i, m) in a.materials.iter().enumerate() {
        let (loaded, bsdf) = common::material(m)?;
        let label = labels.get(i).cloned().unwrap_or_else(|| material_label(m, loaded.desc.type_name()));
        for (p, (perp, _)) in planes.iter().enumerate() {
            panels[p].push(Curve {
                label: label.clone(),
                color: PALETTE[i % PALETTE.len()],
                points: lobe_curve(&bsdf, theta_i, *perp, a.cosine, 360),
                dashed: i >= PALETTE.len(),
            });
        }
    }
    // One scale for both panels, so that they compare.
    let vmax = nice_ceiling(panels.iter().flatten().flat_map(|c| c.points.iter().map(|p| p.1)).fold(0.0, f64::max));
    let (pw, ph) = (560.0, 380.0);
    let legend_h = 16.0 * a.materials.len() as f64 + 30.0;
    let mut canvas = Canvas::new((pw * planes.len() as f64) as usize, (ph + legend_h) as usize);
    let quantity = if a.cosine { "f cos(theta_o)" } else { "f" };
    let marks_in = [(theta_i, "light"), (-theta_i, "mirror")];
    let marks_perp = [(0.0, "mirror")];
    for (p, (perp, name)) in planes.iter().enumerate() {
        let title = format!("{quantity}, theta_i = {}°, {name}", a.theta_i);
        let panel = PolarPanel {
            title: &title,
            curves: &panels[p],
            marks: if *perp { &marks_perp } else { &marks_in },
            log_decades: if a.log > 0.0 { Some(a.log) } else { None },
            max: Some(vmax),
        };
        panel.draw(&mut canvas, pw * p as f64, 0.0, pw, ph);
    }
    legend(&mut canvas, 30.0, ph + 10.0, &panels[0]);
    for o in &a.out {
        canvas.save(o).map_err(|e| anyhow!("{e}"))?;
    }
    Ok(())
}

/// The plot of `brdfkit albedo --plot`: rho against theta_o per channel, with the material's
/// label as the title.
pub fn albedo_plot(rows: &[(f64, Rgb, Rgb)], title: &str, out: &Path) -> Result<()> {
    super::render::check_output(out, &["svg", "png"])?;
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
    let ymax = rows.iter().map(|(_, m, _)| m.max_component()).fold(0.0, f64::max);
    let plot = XyPlot {
        title,
        x_label: "theta_o (degrees)",
        y_label: "rho(theta_o)",
        x_range: (0.0, 90.0),
        y_range: Some((0.0, nice_ceiling(ymax.max(1.0)))),
        x_ticks: &[0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0],
        curves: &curves,
    };
    plot.draw(640, 420).save(out).map_err(|e| anyhow!("{e}"))
}
