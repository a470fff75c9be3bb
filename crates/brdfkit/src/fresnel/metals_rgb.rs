//! RGB optical constants (eta, k) of metals, derived from measured spectra.
//!
//! GENERATED FILE, do not edit. Regenerate from the workspace root with
//!
//! ```text
//! cargo run -p brdfkit --example derive_metals > metals_rgb.rs.tmp \
//!     && mv metals_rgb.rs.tmp crates/brdfkit/src/fresnel/metals_rgb.rs
//! ```
//!
//! Source data: `../shared/data/spectra/metals` (relative to the workspace root), measured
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
pub struct Metal {
    /// Chemical symbol, e.g. "Au".
    pub symbol: &'static str,
    /// English name, e.g. "gold".
    pub name: &'static str,
    /// Real part of the index of refraction, per channel.
    pub eta: [f64; 3],
    /// Extinction coefficient (imaginary part), per channel.
    pub k: [f64; 3],
    /// Stem of the source files: `{source_file}.eta.spd` and `{source_file}.k.spd`.
    pub source_file: &'static str,
}

/// The metals, by chemical symbol.
pub const METALS: &[Metal] = &[
    Metal {
        symbol: "Ag",
        name: "silver",
        eta: [0.12846967899611153, 0.12352846351787627, 0.15089239061477855],
        k: [4.064881640031644, 3.286322670614846, 2.391750457966086],
        source_file: "Ag",
    },
    Metal {
        symbol: "Al",
        name: "aluminium",
        eta: [1.407420343062681, 0.926654818687127, 0.5840363871015197],
        k: [7.740399923366515, 6.602608527765484, 5.360294472729215],
        source_file: "Al",
    },
    Metal {
        symbol: "Au",
        name: "gold",
        eta: [0.08005040468379787, 0.4046545609529731, 1.561354106486566],
        k: [3.3904622882285644, 2.5037728492075177, 1.7708938122534326],
        source_file: "Au",
    },
    Metal {
        symbol: "Be",
        name: "beryllium",
        eta: [3.485474851871828, 3.35645519045696, 3.0724145425303133],
        k: [3.1830931946785483, 3.1746450770503882, 3.1561286687778662],
        source_file: "Be",
    },
    Metal {
        symbol: "Cr",
        name: "chromium",
        eta: [3.6815469581376403, 3.0662514646261885, 1.8559849899914729],
        k: [4.309934874807299, 4.46110783794614, 4.150250392844222],
        source_file: "Cr",
    },
    Metal {
        symbol: "Cu",
        name: "copper",
        eta: [0.10449421869038411, 0.9781710308872108, 1.20467203429594],
        k: [3.273334066585269, 2.5923520175630603, 2.369245864301808],
        source_file: "Cu",
    },
    // mercury: liquid.
    Metal {
        symbol: "Hg",
        name: "mercury",
        eta: [2.0277202892848107, 1.5153125915225636, 1.0162083273005025],
        k: [5.303975388334262, 4.604703130788948, 3.7909740297727774],
        source_file: "Hg",
    },
    Metal {
        symbol: "Ir",
        name: "iridium",
        eta: [2.5938180976835308, 2.1920945611303364, 1.7905665519675265],
        k: [4.674026132396167, 4.283925574202297, 3.6147354593898733],
        source_file: "Ir",
    },
    // potassium: data end at 861 nm; held constant beyond.
    Metal {
        symbol: "K",
        name: "potassium",
        eta: [0.053689739817753324, 0.04884073269856843, 0.04214947013239051],
        k: [1.7725341925948452, 1.4195977834980278, 1.0191549937015922],
        source_file: "K",
    },
    // lithium: data end at 751 nm; held constant beyond.
    Metal {
        symbol: "Li",
        name: "lithium",
        eta: [0.22095788531238333, 0.20665370714069073, 0.241211643365293],
        k: [2.9786323558648284, 2.4331572503625525, 1.853915000380511],
        source_file: "Li",
    },
    Metal {
        symbol: "Mo",
        name: "molybdenum",
        eta: [3.7330835505494995, 3.7131537704210538, 3.0649851382983613],
        k: [3.384098034081465, 3.6123128401257074, 3.474875132139458],
        source_file: "Mo",
    },
    // sodium: only Palik's data (Na_palik) is in the folder.
    Metal {
        symbol: "Na",
        name: "sodium",
        eta: [0.04923665425803418, 0.05928600530845185, 0.06796263485707221],
        k: [2.6708668558667705, 2.224574650441892, 1.7529185687383695],
        source_file: "Na_palik",
    },
    Metal {
        symbol: "Nb",
        name: "niobium",
        eta: [2.837396712897076, 2.939587939550829, 2.645304544370288],
        k: [2.852510724444008, 2.886946069719185, 2.8443996347675933],
        source_file: "Nb",
    },
    // nickel: only Palik's data (Ni_palik) is in the folder.
    Metal {
        symbol: "Ni",
        name: "nickel",
        eta: [1.9793459733736403, 1.7536285016831588, 1.617176837847087],
        k: [3.7754807115071687, 3.2123509424715264, 2.599355863938583],
        source_file: "Ni_palik",
    },
    Metal {
        symbol: "Rh",
        name: "rhodium",
        eta: [2.1595806935539743, 1.9600802385323002, 1.7224931122642175],
        k: [5.68054555156057, 4.955671254721908, 4.389991884845882],
        source_file: "Rh",
    },
    Metal {
        symbol: "Ta",
        name: "tantalum",
        eta: [1.654062586247133, 2.5258147762983896, 2.8823513251505255],
        k: [1.9938418258175499, 1.8427810080508025, 2.1322565015816104],
        source_file: "Ta",
    },
    // vanadium: only Palik's data (V_palik) is in the folder.
    Metal {
        symbol: "V",
        name: "vanadium",
        eta: [3.548600719825637, 3.6994474728386804, 3.062054915583834],
        k: [2.876447857151997, 3.0515606690945147, 3.415498202113355],
        source_file: "V_palik",
    },
    Metal {
        symbol: "W",
        name: "tungsten",
        eta: [3.6372272826477676, 3.480444300484855, 3.2996029189047187],
        k: [2.916963829543931, 2.745858773308932, 2.508969600618519],
        source_file: "W",
    },
];
