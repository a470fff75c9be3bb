//! `brdfkit eval MATERIAL --pairs FILE [--pdf] [--format text|f32]`: f(wo, wi) for each pair.
//!
//! Two formats, both streamed in bounded memory: text (`text.rs`), one pair a line evaluated in
//! f64, the reference precision; and f32 records (`records.rs`), evaluated by the batch path at
//! the active SIMD level.

mod records;
mod text;

use anyhow::{Result, anyhow};
use brdfkit::TransportMode;
use clap::ValueEnum;
use std::io::{Read, Seek};
use std::os::fd::AsFd;

#[derive(clap::Args)]
pub struct Args {
    /// Material: a .json/.toml file or inline JSON
    material: String,
    /// File of pairs `wo_x wo_y wo_z wi_x wi_y wi_z` (spaces or commas, # comments); - for stdin
    #[arg(long)]
    pairs: String,
    /// Also print the solid-angle pdf of sampling wi given wo
    #[arg(long)]
    pdf: bool,
    /// Transport mode (only transmission differs)
    #[arg(long, value_enum, default_value_t = Mode::Radiance)]
    mode: Mode,
    /// text: lines in, `r g b [pdf]` lines out, f64. f32: records of six little-endian float32
    /// (wo, wi) in, records of three (four with --pdf) out, by the f32 batch path
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
    /// Accepted by every command; this one writes nothing on stderr but errors
    #[arg(long, short)]
    #[allow(dead_code)]
    quiet: bool,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum Mode {
    Radiance,
    Importance,
}

impl From<Mode> for TransportMode {
    fn from(m: Mode) -> TransportMode {
        match m {
            Mode::Radiance => TransportMode::Radiance,
            Mode::Importance => TransportMode::Importance,
        }
    }
}

#[derive(Clone, Copy, PartialEq, ValueEnum)]
pub enum Format {
    Text,
    F32,
}

pub fn run(a: Args) -> Result<()> {
    let (_, bsdf) = crate::common::material(&a.material)?;
    if a.format == Format::F32 && std::io::IsTerminal::is_terminal(&std::io::stdout()) {
        return Err(anyhow!("--format f32 writes binary records: redirect stdout to a file or a pipe"));
    }
    // A regular file (stdin included) is read at offsets by the f32 format's cores; anything
    // else as a stream.
    let file = if a.pairs == "-" {
        std::fs::File::from(std::io::stdin().as_fd().try_clone_to_owned()?)
    } else {
        let f = std::fs::File::open(&a.pairs)
            .map_err(|e| anyhow!("cannot read pairs file '{}': {}", a.pairs, brdfkit::fileio::reason(&e)))?;
        if f.metadata().map(|m| m.is_dir()).unwrap_or(false) {
            return Err(anyhow!("pairs file '{}' is a folder, not a file", a.pairs));
        }
        f
    };
    let input = match file.metadata() {
        Ok(m) if m.is_file() && a.format == Format::F32 => {
            let start = (&file).stream_position().unwrap_or(0);
            records::Input::File { file, start, end: m.len().max(start) }
        }
        _ => records::Input::Stream(Box::new(file)),
    };
    let name = if a.pairs == "-" { "stdin".to_string() } else { format!("'{}'", a.pairs) };
    let mode: TransportMode = a.mode.into();
    match a.format {
        Format::Text => {
            let reader: Box<dyn Read + Send> = match input {
                records::Input::File { file, .. } => Box::new(file),
                records::Input::Stream(r) => r,
            };
            text::run(&bsdf, reader, &name, mode, a.pdf)
        }
        Format::F32 => records::run(&bsdf, input, &name, mode, a.pdf),
    }
}

/// Runs `fill` on its own thread, which fills chunks (recycled through the returned sender) and
/// sends each to the receiver, so that the next chunk is read while one is evaluated. `fill`
/// returns Ok(false) at the end of the input. The thread is not joined: on an error the command
/// ends while it may still wait for input.
fn read_ahead<C: Default + Send + 'static>(
    mut fill: impl FnMut(&mut C) -> Result<bool, String> + Send + 'static,
) -> (std::sync::mpsc::Receiver<Result<C, String>>, std::sync::mpsc::Sender<C>) {
    let (to_eval, chunks) = std::sync::mpsc::sync_channel::<Result<C, String>>(1);
    let (recycle, spare) = std::sync::mpsc::channel::<C>();
    std::thread::spawn(move || {
        loop {
            let mut c = spare.try_recv().unwrap_or_default();
            match fill(&mut c) {
                Ok(true) => {
                    if to_eval.send(Ok(c)).is_err() {
                        return;
                    }
                }
                Ok(false) => return,
                Err(e) => {
                    let _ = to_eval.send(Err(e));
                    return;
                }
            }
        }
    });
    (chunks, recycle)
}
