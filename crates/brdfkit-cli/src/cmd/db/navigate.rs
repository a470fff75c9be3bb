//! `brdfkit db navigate (TABLE | --material NAME) --model MODEL --traits TRAITS.json --trait T
//! --amount A [--steps N] --out OUT [--sweep F.png]`.

use crate::common;
use anyhow::{Result, anyhow};
use brdfkit_datadriven::pictures::{SphereStyle, bsdf_of, sphere_row};
use brdfkit_datadriven::traits::navigate;
use std::io::Write;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// A MERL table to start from
    table: Option<String>,
    /// Start from a material of the database instead
    #[arg(long, conflicts_with = "table")]
    material: Option<String>,
    #[arg(long)]
    model: String,
    #[arg(long)]
    traits: String,
    #[arg(long = "trait")]
    trait_name: String,
    /// How far, in units of the trait's SVM decision value (negative: less of the trait)
    #[arg(long, allow_hyphen_values = true)]
    amount: f64,
    #[arg(long, default_value_t = 1, value_parser = crate::args::whole(1, 1000), allow_negative_numbers = true)]
    steps: usize,
    /// With one step a .binary table; with several, a folder for step-1.binary, step-2.binary, ...
    #[arg(long)]
    out: PathBuf,
    /// Also render the start and every step as a labelled row of spheres
    #[arg(long)]
    sweep: Option<PathBuf>,
    /// Size of each sphere's cell in the sweep, pixels
    #[arg(long, default_value_t = 160, value_parser = crate::args::whole(16, 1024), allow_negative_numbers = true)]
    cell: usize,
    /// Samples per pixel of the sweep
    #[arg(long, default_value_t = 32, value_parser = crate::args::whole(1, 1 << 16), allow_negative_numbers = true)]
    spp: usize,
    /// Project every step through the model's embedding (its encoder and decoder) onto the
    /// data's manifold; off by default, since the charting decoder of the 100 merl-fits
    /// materials is less accurate than the linear space (see `db compare`)
    #[arg(long)]
    manifold: bool,
}

pub fn run(a: Args) -> Result<()> {
    let model = super::load_model(&a.model)?;
    let set = super::classify::load_traits(&a.traits, &model)?;
    let t = set.get(&a.trait_name).map_err(|e| anyhow!("{e}"))?;
    if !a.amount.is_finite() {
        return Err(anyhow!("--amount must be a finite number"));
    }
    if let Some(s) = &a.sweep {
        crate::common::check_output_as(s, "--sweep", &["png"], &[])?;
    }
    if a.steps == 1 {
        crate::common::check_output(&a.out, &[])?;
    } else if a.out.exists() && !a.out.is_dir() {
        return Err(anyhow!("--out '{}' must be a folder with --steps {}", a.out.display(), a.steps));
    }
    let (start, start_name) = match (&a.table, &a.material) {
        (Some(t), None) => {
            let table = super::read_table(t)?;
            let rho = model.values_of_table(&table, t).map_err(|e| anyhow!("{e}"))?;
            (model.project_mapped(&model.map(&rho), model.k).map_err(|e| anyhow!("{e}"))?, t.clone())
        }
        (None, Some(m)) => {
            let i = model.index_of(m).ok_or_else(|| anyhow!("--material '{m}' is not in the model"))?;
            (model.coords_of(i)[..model.k].to_vec(), m.clone())
        }
        _ => return Err(anyhow!("give a TABLE or --material NAME to start from")),
    };
    let mut full = start.clone();
    full.resize(model.rank(), 0.0);
    let s0 = set.score(t, &full);
    let steps = navigate(&model, &set, t, &start, a.amount, a.steps, a.manifold).map_err(|e| anyhow!("{e}"))?;
    let mut w = common::stdout();
    writeln!(w, "start {start_name}: {} score {s0:.4}", t.name)?;
    if a.steps == 1 {
        model.to_table(&steps[0].rho).write(&a.out).map_err(|e| anyhow!("{e}"))?;
    } else {
        std::fs::create_dir_all(&a.out)
            .map_err(|e| anyhow!("cannot create '{}': {}", a.out.display(), brdfkit::material::io_reason(&e)))?;
    }
    for (i, s) in steps.iter().enumerate() {
        let path = if a.steps == 1 { a.out.clone() } else { a.out.join(format!("step-{}.binary", i + 1)) };
        if a.steps > 1 {
            model.to_table(&s.rho).write(&path).map_err(|e| anyhow!("{e}"))?;
        }
        writeln!(
            w,
            "step {}: score {:.4}, max albedo {:.4}{}{} -> {}",
            i + 1,
            s.score,
            s.max_albedo,
            if s.energy_scale < 1.0 {
                format!(", scaled by {:.4} to conserve energy", s.energy_scale)
            } else {
                String::new()
            },
            if s.clamped_negative > 0 {
                format!(", {} negative values clamped", s.clamped_negative)
            } else {
                String::new()
            },
            path.display()
        )?;
    }
    if let Some(sw) = &a.sweep {
        let start_rho = model.decode(&start).map_err(|e| anyhow!("{e}"))?;
        let mut bsdfs = vec![bsdf_of(&model, &start_rho)];
        let mut labels = vec![format!("start {s0:+.2}")];
        for s in &steps {
            bsdfs.push(bsdf_of(&model, &s.rho));
            labels.push(format!("{:+.2}", s.score));
        }
        let title = format!("{start_name}: {} {:+}", t.name, a.amount);
        let pic = sphere_row(&bsdfs, &labels, bsdfs.len(), SphereStyle { cell: a.cell, spp: a.spp }, Some(&title))
            .map_err(|e| anyhow!("{e}"))?;
        pic.save_png(sw).map_err(|e| anyhow!("{e}"))?;
        writeln!(w, "wrote {}", sw.display())?;
    }
    common::flush(w)
}
