//! `brdfkit db directions --model MODEL --n N --out dirs.csv`.

use crate::common;
use anyhow::{Result, anyhow};
use brdfkit_datadriven::sparse;
use std::io::Write;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    #[arg(long)]
    model: String,
    /// Directions to propose
    #[arg(long, value_parser = crate::args::whole(1, 100_000), allow_negative_numbers = true)]
    n: usize,
    /// Components the measurements must determine (default: all the model keeps)
    #[arg(long, value_parser = crate::args::whole(1, crate::args::UNBOUNDED as usize), allow_negative_numbers = true)]
    components: Option<usize>,
    /// Regularisation, as in `db reconstruct --samples`
    #[arg(long, default_value_t = 0.01, allow_negative_numbers = true)]
    lambda: f64,
    /// Candidate bins searched (pseudo-random, seeded)
    #[arg(long, default_value_t = 4000, value_parser = crate::args::whole(1, 1_000_000), allow_negative_numbers = true)]
    candidates: usize,
    #[arg(long, default_value_t = 0, value_parser = crate::args::whole_u64(0, u64::MAX), allow_negative_numbers = true)]
    seed: u64,
    /// CSV of wi_x,wi_y,wi_z,wo_x,wo_y,wo_z (bin centres)
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: Args) -> Result<()> {
    let model = super::load_model(&a.model)?;
    let k = super::components(&model, a.components)?;
    if !(a.lambda > 0.0 && a.lambda.is_finite()) {
        return Err(anyhow!("--lambda must be a positive number, got {}", a.lambda));
    }
    if a.candidates < a.n {
        return Err(anyhow!("--candidates must be at least --n ({}), got {}", a.n, a.candidates));
    }
    crate::common::check_output(&a.out, &[])?;
    let p = sparse::propose(&model, a.n, k, a.lambda, a.candidates, a.seed).map_err(|e| anyhow!("{e}"))?;
    let mut text = String::from(
        "# wi_x,wi_y,wi_z,wo_x,wo_y,wo_z: measurement directions (bin centres) from brdfkit db directions\n",
    );
    for (wi, wo) in &p.directions {
        text.push_str(&format!("{:.9},{:.9},{:.9},{:.9},{:.9},{:.9}\n", wi.x, wi.y, wi.z, wo.x, wo.y, wo.z));
    }
    brdfkit_render::image::write_atomic(&a.out, text.as_bytes()).map_err(|e| anyhow!("{e}"))?;
    let mut w = common::stdout();
    writeln!(w, "wrote {} ({} directions for {k} components)", a.out.display(), p.directions.len())?;
    writeln!(w, "condition number: {:.3e} (random directions: {:.3e})", p.condition, p.random_condition)?;
    common::flush(w)
}
