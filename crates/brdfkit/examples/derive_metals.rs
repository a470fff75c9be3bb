//! Derives the RGB optical constants of `brdfkit::fresnel::metals_rgb` from measured spectra
//! and prints that file's Rust source on standard output.
//!
//! ```text
//! cargo run -p brdfkit --example derive_metals > metals_rgb.rs.tmp \
//!     && mv metals_rgb.rs.tmp crates/brdfkit/src/fresnel/metals_rgb.rs
//! cargo run -p brdfkit --example derive_metals -- /other/metals/folder   # another data folder
//! ```
//!
//! (Through a temporary file: the crate, and so this example, does not compile while
//! `metals_rgb.rs` is empty, which a direct `> crates/.../metals_rgb.rs` would make it.)
//!
//! The folder holds `NAME.eta.spd` and `NAME.k.spd` per conductor; the default is
//! `../shared/data/spectra/metals` relative to the workspace root. Each spectrum is converted
//! with `brdfkit::spectrum::sampled::metal_rgb_from_files` (reflectance-like under D65, so
//! constant eta or k gives a grey triple); `tests/metals_table.rs` checks the committed table
//! against the same function.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use brdfkit::spectrum::sampled::metal_rgb_from_files;

/// The default data folder, as written in the generated header (relative to the workspace root).
const DEFAULT_DIR_DISPLAY: &str = "../shared/data/spectra/metals";

/// The generated file, and the temporary file the regeneration command writes first.
const TARGET: &str = "crates/brdfkit/src/fresnel/metals_rgb.rs";
const TMP: &str = "metals_rgb.rs.tmp";

/// One table entry to derive: symbol, English name, file stem, and a remark for the table.
struct Entry {
    symbol: &'static str,
    name: &'static str,
    stem: &'static str,
    remark: Option<&'static str>,
}

const fn e(symbol: &'static str, name: &'static str, stem: &'static str) -> Entry {
    Entry { symbol, name, stem, remark: None }
}

const fn r(symbol: &'static str, name: &'static str, stem: &'static str, remark: &'static str) -> Entry {
    Entry { symbol, name, stem, remark: Some(remark) }
}

/// The pure metals of the folder. Where a plain and a `_palik` file both exist the plain one is
/// used; nickel, sodium and vanadium exist only as `_palik` files.
const ENTRIES: &[Entry] = &[
    e("Ag", "silver", "Ag"),
    e("Al", "aluminium", "Al"),
    e("Au", "gold", "Au"),
    e("Be", "beryllium", "Be"),
    e("Cr", "chromium", "Cr"),
    e("Cu", "copper", "Cu"),
    r("Hg", "mercury", "Hg", "liquid"),
    e("Ir", "iridium", "Ir"),
    r("K", "potassium", "K", "data end at 861 nm; held constant beyond"),
    r("Li", "lithium", "Li", "data end at 751 nm; held constant beyond"),
    e("Mo", "molybdenum", "Mo"),
    r("Na", "sodium", "Na_palik", "only Palik's data (Na_palik) is in the folder"),
    e("Nb", "niobium", "Nb"),
    r("Ni", "nickel", "Ni_palik", "only Palik's data (Ni_palik) is in the folder"),
    e("Rh", "rhodium", "Rh"),
    e("Ta", "tantalum", "Ta"),
    r("V", "vanadium", "V_palik", "only Palik's data (V_palik) is in the folder"),
    e("W", "tungsten", "W"),
];

/// `[a, b, c]` as rustfmt lays it out in a struct field at depth 2: on one line when it is at
/// most 60 characters wide between the brackets (rustfmt's default `array_width`), else one
/// element per line.
fn fmt3(v: [f64; 3]) -> String {
    let one_line = format!("[{:?}, {:?}, {:?}]", v[0], v[1], v[2]);
    if one_line.len() - 2 <= 60 {
        one_line
    } else {
        format!("[\n            {:?},\n            {:?},\n            {:?},\n        ]", v[0], v[1], v[2])
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() > 1 || args.first().is_some_and(|a| a == "-h" || a == "--help") {
        eprintln!("usage: derive_metals [METALS_FOLDER]   (default: {DEFAULT_DIR_DISPLAY} from the workspace root)");
        return ExitCode::from(2);
    }
    let (dir, dir_display, command) = match args.first() {
        Some(d) => (
            PathBuf::from(d),
            d.clone(),
            format!("cargo run -p brdfkit --example derive_metals -- {d} > {TMP} \\\n//!     && mv {TMP} {TARGET}"),
        ),
        None => (
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../").join(DEFAULT_DIR_DISPLAY),
            DEFAULT_DIR_DISPLAY.to_string(),
            format!("cargo run -p brdfkit --example derive_metals > {TMP} \\\n//!     && mv {TMP} {TARGET}"),
        ),
    };
    if !dir.is_dir() {
        eprintln!(
            "derive_metals: {} is not a folder (looked for the metals' .eta.spd/.k.spd files there)",
            dir.display()
        );
        return ExitCode::FAILURE;
    }

    let mut out = String::new();
    let _ = write!(
        out,
        "\
//! RGB optical constants (eta, k) of metals, derived from measured spectra.
//!
//! GENERATED FILE, do not edit. Regenerate from the workspace root with
//!
//! ```text
//! {command}
//! ```
//!
//! Source data: `{dir_display}` (relative to the workspace root), measured
//! optical constants distributed with pbrt-v2's scenes (`scenes/spds/metals`: Palik et al. and
//! others, from the luxpop.com database), one `NAME.eta.spd` and one `NAME.k.spd` per metal.
//!
//! Each spectrum is converted to linear sRGB by
//! `spectrum::sampled::metal_rgb_from_files`: as a reflectance-like quantity under D65, so a
//! wavelength-independent eta or k gives a grey triple. `tests/metals_table.rs` re-derives every
//! entry from the files.
//!
//! Nickel, sodium and vanadium come from Palik's data (`Ni_palik`, `Na_palik`, `V_palik`), the
//! only files for them; elsewhere the plain file is used where a `_palik` one also exists. The
//! folder has no data for plain titanium (only TiC, TiN and TiO2), so there is no Ti entry.

/// A conductor's complex index of refraction `eta + i k` in linear sRGB.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metal {{
    /// Chemical symbol, e.g. \"Au\".
    pub symbol: &'static str,
    /// English name, e.g. \"gold\".
    pub name: &'static str,
    /// Real part of the index of refraction, per channel.
    pub eta: [f64; 3],
    /// Extinction coefficient (imaginary part), per channel.
    pub k: [f64; 3],
    /// Stem of the source files: `{{source_file}}.eta.spd` and `{{source_file}}.k.spd`.
    pub source_file: &'static str,
}}

/// The metals, by chemical symbol.
pub const METALS: &[Metal] = &[
"
    );
    for m in ENTRIES {
        let eta_path = dir.join(format!("{}.eta.spd", m.stem));
        let k_path = dir.join(format!("{}.k.spd", m.stem));
        let (eta, k) = match metal_rgb_from_files(&eta_path, &k_path) {
            Ok(v) => v,
            Err(err) => {
                eprintln!("derive_metals: {err}");
                return ExitCode::FAILURE;
            }
        };
        if !(eta.is_finite() && k.is_finite()) || eta.min_component() <= 0.0 || k.min_component() < 0.0 {
            eprintln!("derive_metals: {}: implausible RGB constants eta {eta}, k {k}", m.stem);
            return ExitCode::FAILURE;
        }
        eprintln!("{:<3} {:<11} eta {eta}  k {k}  ({})", m.symbol, m.name, m.stem);
        if let Some(remark) = m.remark {
            let _ = writeln!(out, "    // {}: {remark}.", m.name);
        }
        let _ = write!(
            out,
            "    Metal {{
        symbol: {:?},
        name: {:?},
        eta: {},
        k: {},
        source_file: {:?},
    }},
",
            m.symbol,
            m.name,
            fmt3(eta.0),
            fmt3(k.0),
            m.stem
        );
    }
    out.push_str("];\n");
    print!("{out}");
    ExitCode::SUCCESS
}
