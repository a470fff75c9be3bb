//! `brdfkit db compare --model MODEL [--dims 5,10,15] [--random N]`: the nonlinear embedding
//! against PCA, leave-one-out over the database, and the validity of random points of each space.

use super::with_progress;
use crate::common;
use anyhow::{Result, anyhow};
use brdfkit_datadriven::embed::{check_dims, leave_one_out, random_validity};
use std::io::Write;

#[derive(clap::Args)]
pub struct Args {
    #[arg(long)]
    model: String,
    /// Dimensions compared
    #[arg(long, value_delimiter = ',', default_value = "5,10,15", value_parser = crate::args::whole(1, crate::args::UNBOUNDED as usize), allow_negative_numbers = true)]
    dims: Vec<usize>,
    /// Random points drawn from each space for the validity check (0: skip it)
    #[arg(long, default_value_t = 100, value_parser = crate::args::whole(0, 100_000), allow_negative_numbers = true)]
    random: usize,
    #[arg(long, default_value_t = 0, value_parser = crate::args::whole_u64(0, u64::MAX), allow_negative_numbers = true)]
    seed: u64,
    /// JSON instead of tables
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args, quiet: bool) -> Result<()> {
    let model = super::load_model(&a.model)?;
    check_dims(&model, &a.dims).map_err(|e| anyhow!("--dims: {e}"))?;
    let coords = model.coordinate_matrix(model.rank());
    let loo = with_progress(quiet, |p| leave_one_out(&coords, model.k, &a.dims, model.columns(), p));
    let validity = if a.random > 0 {
        with_progress(quiet, |p| random_validity(&model, &a.dims, a.random, a.seed, p)).map_err(|e| anyhow!("{e}"))?
    } else {
        Vec::new()
    };
    let mut w = common::stdout();
    if a.json {
        writeln!(
            w,
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({"leave_one_out": loo, "random_points": validity}))?
        )?;
        return common::flush(w);
    }
    writeln!(
        w,
        "leave-one-out over {} materials (mapped-space RMS error; relative: |error| / |material - mean|)",
        model.n()
    )?;
    writeln!(w, "D  pca_rms  charting_rms  pca_relative  charting_relative  charting_failures")?;
    for r in &loo {
        writeln!(
            w,
            "{}  {:.5}  {:.5}  {:.4}  {:.4}  {}",
            r.dim, r.pca_rms, r.embed_rms, r.pca_relative, r.embed_relative, r.failures
        )?;
    }
    if !validity.is_empty() {
        writeln!(w, "random points decoding to a valid BRDF (non-negative, albedo <= 1 at every theta_o)")?;
        writeln!(w, "space  D  valid  non_negative  albedo_ok  of")?;
        for r in &validity {
            writeln!(w, "{}  {}  {}  {}  {}  {}", r.space, r.dim, r.valid, r.non_negative, r.energy_ok, r.count)?;
        }
    }
    common::flush(w)
}
