//! `brdfkit`: evaluate, sample, check, benchmark, tabulate and render reflection models from the
//! command line.

mod args;
mod cmd;
mod common;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "brdfkit",
    version,
    about = "Reflection models: evaluate, sample, check and benchmark BRDFs and BSDFs"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Evaluate f(wo, wi) for direction pairs read from a file or stdin
    Eval(cmd::eval::Args),
    /// Draw importance samples of wi given wo
    Sample(cmd::sample::Args),
    /// Hemispherical-directional reflectance rho(theta_o)
    Albedo(cmd::albedo::Args),
    /// Run the validation suite (on the built-in gallery when no material is given)
    Check(cmd::check::Args),
    /// Measure batch evaluation throughput
    Bench(cmd::bench::Args),
    /// List the models, their parameters and ranges, and the presets
    List(cmd::list::Args),
    /// Render a sphere of the material under the studio, an environment map or lights
    Render(cmd::render::Args),
    /// A labelled row or grid of spheres with one or two fields of the material varied
    Sweep(cmd::sweep::Args),
    /// Polar plot of the lobe in the plane of incidence (SVG or PNG)
    Plot(cmd::plot::Args),
    /// The theta_h x theta_d slice of the BRDF at a fixed phi_d, as an image
    Slice(cmd::slice::Args),
    /// Every model of the built-in gallery on spheres under the studio environment, one PNG
    Gallery(cmd::gallery::Args),
    /// Turn a material or raw measurements into a MERL table (.binary)
    Tabulate(cmd::tabulate::Args),
    /// Generate MERL tables of randomised analytic materials, with a manifest
    Synth(cmd::synth::Args),
    /// Fit a model to measured data or a material, or rank every built-in model
    Fit(cmd::fit::Args),
    /// Write a material for Mitsuba 3 or pbrt-v4
    Export(cmd::export::Args),
    /// The data-driven model: build, info, project, reconstruct, error, traits, navigate, map
    Db(cmd::db::Args),
    /// The interactive explorer in the browser, served by this binary
    Explore(cmd::explore::Args),
}

fn main() {
    common::install_panic_hook();
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => match e.kind() {
            clap::error::ErrorKind::DisplayHelp
            | clap::error::ErrorKind::DisplayVersion
            | clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => e.exit(),
            _ => common::fail_usage(&e.to_string()),
        },
    };
    // A forced SIMD level this CPU lacks (or an unknown one) is refused before any work.
    if let Err(e) = brdfkit::lanes::Level::from_env() {
        eprintln!("error: {e}");
        std::process::exit(common::EXIT_ERROR);
    }
    // The explorer's server shuts down gracefully on its own; every other command removes its
    // temporaries on SIGINT and SIGTERM.
    if !matches!(cli.command, Command::Explore(_)) {
        common::install_signal_handlers();
    }
    let result = match cli.command {
        Command::Eval(a) => cmd::eval::run(a),
        Command::Sample(a) => cmd::sample::run(a),
        Command::Albedo(a) => cmd::albedo::run(a),
        Command::Check(a) => cmd::check::run(a),
        Command::Bench(a) => cmd::bench::run(a),
        Command::List(a) => cmd::list::run(a),
        Command::Render(a) => cmd::render::run(a),
        Command::Sweep(a) => cmd::sweep::run(a),
        Command::Plot(a) => cmd::plot::run(a),
        Command::Slice(a) => cmd::slice::run(a),
        Command::Gallery(a) => cmd::gallery::run(a),
        Command::Tabulate(a) => cmd::tabulate::run(a),
        Command::Synth(a) => cmd::synth::run(a),
        Command::Fit(a) => cmd::fit::run(a),
        Command::Export(a) => cmd::export::run(a),
        Command::Db(a) => cmd::db::run(a),
        Command::Explore(a) => cmd::explore::run(a),
    };
    common::finish(result);
}
