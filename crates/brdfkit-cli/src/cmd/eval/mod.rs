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
#[cfg(unix)]
use std::io::Seek;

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
    let input = if a.pairs == "-" {
        stdin_input(a.format)?
    } else {
        let f = std::fs::File::open(&a.pairs)
            .map_err(|e| anyhow!("cannot read pairs file '{}': {}", a.pairs, brdfkit::fileio::reason(&e)))?;
        if f.metadata().map(|m| m.is_dir()).unwrap_or(false) {
            return Err(anyhow!("pairs file '{}' is a folder, not a file", a.pairs));
        }
        file_input(f, a.format)
    };
    let name = if a.pairs == "-" { "stdin".to_string() } else { format!("'{}'", a.pairs) };
    let mode: TransportMode = a.mode.into();
    match a.format {
        Format::Text => text::run(&bsdf, input.into_reader(), &name, mode, a.pdf),
        Format::F32 => records::run(&bsdf, input, &name, mode, a.pdf),
    }
}

/// A regular file is read at offsets by the f32 format's cores (on Unix, where a file can be read
/// at an offset without moving its position); anything else, and the text format, as a stream.
fn file_input(file: std::fs::File, format: Format) -> records::Input {
    #[cfg(unix)]
    if format == Format::F32 {
        if let Ok(m) = file.metadata() {
            if m.is_file() {
                let start = (&file).stream_position().unwrap_or(0);
                return records::Input::File { file, start, end: m.len().max(start) };
            }
        }
    }
    #[cfg(not(unix))]
    let _ = format;
    records::Input::Stream(Box::new(file))
}

/// Standard input: a file when it is redirected from one (read from where it stands).
fn stdin_input(format: Format) -> Result<records::Input> {
    #[cfg(unix)]
    {
        use std::os::fd::AsFd;
        Ok(file_input(std::fs::File::from(std::io::stdin().as_fd().try_clone_to_owned()?), format))
    }
    #[cfg(not(unix))]
    {
        let _ = format;
        Ok(records::Input::Stream(Box::new(std::io::stdin())))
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
