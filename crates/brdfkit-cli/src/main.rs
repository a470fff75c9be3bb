//! `brdfkit`: evaluate, sample, check and benchmark reflection models from the command line.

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
    /// Turn a material or raw measurements into a MERL table (.binary)
    Tabulate(cmd::tabulate::Args),
    /// Generate MERL tables of randomised analytic materials, with a manifest
    Synth(cmd::synth::Args),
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
    let result = match cli.command {
        Command::Eval(a) => cmd::eval::run(a),
        Command::Sample(a) => cmd::sample::run(a),
        Command::Albedo(a) => cmd::albedo::run(a),
        Command::Check(a) => cmd::check::run(a),
        Command::Bench(a) => cmd::bench::run(a),
        Command::List(a) => cmd::list::run(a),
        Command::Tabulate(a) => cmd::tabulate::run(a),
        Command::Synth(a) => cmd::synth::run(a),
    };
    common::finish(result);
}
