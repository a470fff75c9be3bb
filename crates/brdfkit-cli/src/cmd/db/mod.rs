//! `brdfkit db ...`: the data-driven reflectance model (Matusik et al. 2003): build a model from a
//! database of tables, inspect it, project and reconstruct tables, measure errors, learn traits,
//! classify, navigate, and draw the map. The work is in `brdfkit-datadriven`; these files parse
//! the arguments and print.

mod build;
mod classify;
mod compare;
mod directions;
mod error;
mod info;
mod map;
mod navigate;
mod project;
mod reconstruct;
mod traits;

use crate::common;
use anyhow::{Result, anyhow};
use brdfkit_datadriven::{Model, Progress};
use std::path::Path;

#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    cmd: Cmd,
    /// No progress bar or notes on stderr (accepted by every db subcommand)
    #[arg(long, short, global = true)]
    quiet: bool,
}

#[derive(clap::Subcommand)]
enum Cmd {
    /// Build a model from a folder of MERL tables or a .jsonl of materials
    Build(build::Args),
    /// The model's materials, mapping, bins and singular values
    Info(info::Args),
    /// The coordinates of a table in the model
    Project(project::Args),
    /// A table from a table, coordinates or scattered samples
    Reconstruct(reconstruct::Args),
    /// Measurement directions that condition the reconstruction from samples best
    Directions(directions::Args),
    /// Reconstruction error against the number of components
    Error(error::Args),
    /// Train one SVM a trait on the materials' coordinates
    Traits(traits::Args),
    /// Each trait's score and label for a table
    Classify(classify::Args),
    /// Move a material along a trait's direction
    Navigate(navigate::Args),
    /// A 2D map of the database, each material a rendered sphere
    Map(map::Args),
    /// The nonlinear embedding against PCA (leave-one-out) and the validity of random points
    Compare(compare::Args),
}

pub fn run(a: Args) -> Result<()> {
    match a.cmd {
        Cmd::Build(b) => build::run(b, a.quiet),
        Cmd::Info(c) => info::run(c),
        Cmd::Project(c) => project::run(c),
        Cmd::Reconstruct(c) => reconstruct::run(c),
        Cmd::Directions(c) => directions::run(c),
        Cmd::Error(c) => error::run(c),
        Cmd::Traits(t) => traits::run(t, a.quiet),
        Cmd::Classify(c) => classify::run(c),
        Cmd::Navigate(c) => navigate::run(c),
        Cmd::Map(c) => map::run(c),
        Cmd::Compare(c) => compare::run(c, a.quiet),
    }
}

/// Run `f` with a progress bar whose stages `f` opens.
pub fn with_progress<T>(quiet: bool, f: impl FnOnce(&Progress) -> T) -> T {
    let pb = common::progress(0, quiet, "db");
    let start = |what: &str, len: u64| {
        pb.set_message(what.to_string());
        pb.set_length(len);
        pb.set_position(0);
    };
    let inc = |n: u64| pb.inc(n);
    let out = f(&Progress { start: &start, inc: &inc });
    pb.finish_and_clear();
    out
}

pub fn load_model(path: &str) -> Result<Model> {
    Model::load(Path::new(path)).map_err(|e| anyhow!("{e}"))
}

/// Read a MERL table.
pub fn read_table(path: &str) -> Result<brdfkit::measured::MerlTable> {
    brdfkit::measured::MerlTable::read(Path::new(path)).map_err(|e| anyhow!("{e}"))
}

/// `--components K` against a model: 1..=K.
pub fn components(model: &Model, k: Option<usize>) -> Result<usize> {
    match k {
        None => Ok(model.k),
        Some(k) if k > model.k => {
            Err(anyhow!("--components {k}: the model keeps {} components (rebuild with more)", model.k))
        }
        Some(k) => Ok(k),
    }
}

/// Numbers as JSON, with non-finite values as null.
pub fn json_nums(v: &[f64]) -> serde_json::Value {
    serde_json::Value::Array(
        v.iter().map(|&x| serde_json::Number::from_f64(x).map(Into::into).unwrap_or_default()).collect(),
    )
}
