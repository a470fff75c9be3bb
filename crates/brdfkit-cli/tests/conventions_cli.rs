//! One output convention across the commands: `--quiet` everywhere, `--json` where a report is
//! data, numeric options that accept `1e6` and give their range for any bad value, options that
//! would do nothing refused, errors that name what the user wrote, big renders behind `--force`,
//! and renders under an environment map exposed from the map.

mod common;
use common::{brdfkit, ok, one_line_error, s, temp_dir};

/// Every command and db subcommand, as the help lists them.
const COMMANDS: &[&[&str]] = &[
    &["eval"],
    &["sample"],
    &["albedo"],
    &["check"],
    &["bench"],
    &["list"],
    &["render"],
    &["sweep"],
    &["plot"],
    &["slice"],
    &["gallery"],
    &["tabulate"],
    &["synth"],
    &["fit"],
    &["export"],
    &["explore"],
    &["db", "build"],
    &["db", "info"],
    &["db", "project"],
    &["db", "reconstruct"],
    &["db", "directions"],
    &["db", "error"],
    &["db", "traits"],
    &["db", "classify"],
    &["db", "navigate"],
    &["db", "map"],
    &["db", "compare"],
];

#[test]
fn every_command_takes_quiet() {
    for c in COMMANDS {
        let mut args = c.to_vec();
        args.push("--help");
        let help = ok(&brdfkit(&args));
        assert!(help.contains("--quiet"), "`brdfkit {}` has no --quiet:\n{help}", c.join(" "));
    }
    // The top-level help names no command this list lacks.
    let top = ok(&brdfkit(&["--help"]));
    let listed: Vec<&str> = top
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .filter_map(|l| l.split_whitespace().next())
        .filter(|n| *n != "help")
        .collect();
    for n in listed {
        assert!(COMMANDS.iter().any(|c| c[0] == n), "command {n} is not covered");
    }
}

#[test]
fn reports_are_json_when_asked() {
    let v = |o: String| -> serde_json::Value { serde_json::from_str(&o).unwrap_or_else(|e| panic!("{e}: {o}")) };
    let c = v(ok(&brdfkit(&["check", "lambertian", "--quick", "--quiet", "--json"])));
    assert_eq!(c["passed"], 1, "{c}");
    assert!(c["materials"][0]["checks"].as_array().unwrap().iter().any(|k| k["name"] == "energy"), "{c}");
    let l = v(ok(&brdfkit(&["list", "--json"])));
    let ggx = l["models"].as_array().unwrap().iter().find(|m| m["name"] == "microfacet").expect("microfacet");
    assert!(!ggx["parameters"].as_array().unwrap().is_empty(), "{ggx}");
    assert!(l["materials"].as_array().unwrap().iter().any(|m| m["name"] == "ggx-gold"), "{l}");
    let m = v(ok(&brdfkit(&["list", "--materials", "--json"])));
    assert!(m.get("models").is_none() && m["materials"].as_array().unwrap().len() > 10, "{m}");
    let b = v(ok(&brdfkit(&["bench", "lambertian", "--pairs", "1e5", "--reps", "1", "--quiet", "--json"])));
    assert!(b["evals_per_second"].as_f64().unwrap() > 0.0 && b["pairs"] == 100_000, "{b}");
    let a = v(ok(&brdfkit(&["albedo", "lambertian", "--steps", "2", "--samples", "2e3", "--json"])));
    assert_eq!(a["mode"], "radiance");
    let rows = a["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    assert!((rows[0]["rho"][0].as_f64().unwrap() - 0.8).abs() < 0.05, "{a}");
    assert!(rows[0]["stderr"][0].as_f64().unwrap() >= 0.0, "{a}");
}

#[test]
fn numbers_take_exponents_and_give_their_range() {
    // 1e3 is a thousand samples.
    let t = ok(&brdfkit(&["albedo", "lambertian", "--steps", "1e0", "--samples", "1e3", "--csv"]));
    assert_eq!(t.lines().count(), 2, "{t}");
    let dir = temp_dir("conv-num");
    let out = dir.join("x.png");
    for (opt, val, range) in [
        ("--width", "-5", "[1, 65536]"),
        ("--width", "0", "[1, 65536]"),
        ("--spp", "-1", "[1, 1048576]"),
        ("--spp", "2.5", "fraction"),
        ("--max-depth", "1e9", "[1, 1000]"),
        ("--seed", "-3", "whole number"),
        ("--exposure", "-100", "[-64, 64]"),
    ] {
        let o = brdfkit(&["render", "lambertian", opt, val, "--out", s(&out)]);
        one_line_error(&o, range);
        assert!(!out.exists());
    }
    one_line_error(&brdfkit(&["albedo", "lambertian", "--steps", "-2"]), "[1, 100000]");
    one_line_error(&brdfkit(&["check", "lambertian", "--samples", "10"]), "[1000, 1000000000]");
    one_line_error(&brdfkit(&["sample", "lambertian", "--wo", "0,0,1", "--n", "-1"]), "whole number");
    one_line_error(
        &brdfkit(&["sweep", "lambertian", "--vary", "reflectance=0.5", "--cell", "-4", "--out", s(&out)]),
        "[16, 2048]",
    );
    one_line_error(&brdfkit(&["synth", "--count", "-1", "--out", s(&dir.join("db"))]), "[1, 100000]");
    one_line_error(&brdfkit(&["bench", "lambertian", "--n", "1e12"]), "[1, 500000000]");
    // The ranges of the fitter's and the data-driven model's options are in their parsers too,
    // so they are refused before any file is read.
    let (model, map) = (dir.join("none.safetensors"), dir.join("map.png"));
    let (model, map) = (s(&model), s(&map));
    one_line_error(&brdfkit(&["fit", "ggx-gold", "--model", "ggx", "--max-samples", "10"]), "at least 64");
    one_line_error(&brdfkit(&["fit", "ggx-gold", "--model", "ggx", "--starts", "2e3"]), "[0, 1000]");
    one_line_error(&brdfkit(&["db", "build", s(&dir), "--out", model, "--components", "0"]), "at least 1");
    one_line_error(&brdfkit(&["db", "map", "--model", model, "--out", map, "--cell", "8"]), "[16, 512]");
    one_line_error(&brdfkit(&["db", "map", "--model", model, "--out", map, "--width", "1e5"]), "[200, 8000]");
    one_line_error(&brdfkit(&["db", "project", "t.binary", "--model", model, "--components", "-1"]), "at least 1");
    one_line_error(&brdfkit(&["db", "compare", "--model", model, "--random", "1e6"]), "[0, 100000]");
    for bad in ["0", "1.5", "-0.1", "loud"] {
        let png = dir.join("g.png");
        one_line_error(&brdfkit(&["gallery", "--noise", bad, "--out", s(&png)]), "(0, 1], median or off");
        assert!(!png.exists());
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn options_that_would_do_nothing_are_refused() {
    let dir = temp_dir("conv-noop");
    let exr = dir.join("x.exr");
    for extra in [&["--exposure", "2"][..], &["--tonemap", "aces"][..]] {
        let mut args = vec!["render", "lambertian", "--width", "8", "--height", "8", "--spp", "1", "--out", s(&exr)];
        args.extend_from_slice(extra);
        one_line_error(&brdfkit(&args), "PNG output only");
        let mut args = vec!["gallery", "--cell", "16", "--spp", "1", "--out", s(&exr)];
        args.extend_from_slice(extra);
        one_line_error(&brdfkit(&args), "PNG output only");
    }
    one_line_error(
        &brdfkit(&["sweep", "lambertian", "--vary", "reflectance=0.2,0.8", "--title", "t", "--out", s(&exr)]),
        "--title applies to PNG output only",
    );
    assert!(!exr.exists());
    // The same options with a PNG are fine.
    let png = dir.join("x.png");
    ok(&brdfkit(&[
        "render",
        "lambertian",
        "--width",
        "8",
        "--height",
        "8",
        "--spp",
        "1",
        "--exposure",
        "1",
        "--tonemap",
        "aces",
        "--out",
        s(&png),
    ]));
    assert!(png.exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn sweep_errors_name_the_dotted_path() {
    let dir = temp_dir("conv-sweep");
    let out = dir.join("x.png");
    one_line_error(
        &brdfkit(&["sweep", "ggx-gold", "--vary", "distribution.alpah=0.1,0.2", "--out", s(&out)]),
        "--vary distribution.alpah=0.1",
    );
    one_line_error(
        &brdfkit(&["sweep", "ggx-gold", "--vary", "distribution.alpha=0.1,-3", "--out", s(&out)]),
        "--vary distribution.alpha=-3: distribution.alpha: must be",
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn tabulate_writes_merl_tables_only() {
    let dir = temp_dir("conv-tab");
    for name in ["x.csv", "x.exr", "x"] {
        let out = dir.join(name);
        one_line_error(&brdfkit(&["tabulate", "lambertian", "--out", s(&out)]), "must end in .binary");
        assert!(!out.exists());
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn huge_renders_need_force() {
    let dir = temp_dir("conv-huge");
    let out = dir.join("x.exr");
    one_line_error(
        &brdfkit(&["render", "lambertian", "--width", "20000", "--height", "8", "--out", s(&out)]),
        "needs --force",
    );
    // 16384 x 16384 pixels take about 17 GB of buffers.
    let text = std::fs::read_to_string("/proc/meminfo").unwrap_or_default();
    let total_kib: u64 = text
        .lines()
        .find(|l| l.starts_with("MemTotal:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(0);
    if total_kib > 0 && total_kib * 1024 / 4 < 16384 * 16384 * 64 {
        one_line_error(
            &brdfkit(&["render", "lambertian", "--width", "16384", "--height", "16384", "--out", s(&out)]),
            "add --force",
        );
    } else {
        eprintln!("SKIPPED: the quarter-of-memory refusal (this machine has {total_kib} KiB, more than 68 GB)");
    }
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn renders_under_a_map_are_exposed_from_the_map() {
    // A dim uniform map (0.01): a white Lambertian sphere reflects 0.01, nearly black at 0 stops.
    let dir = temp_dir("conv-exposure");
    let env = dir.join("dim.exr");
    brdfkit_render::Image::filled(64, 32, [0.01; 3]).save(&env, 0.0, brdfkit_render::ToneMap::Clamp).unwrap();
    let auto = dir.join("auto.png");
    let fixed = dir.join("fixed.png");
    let base = ["render", "lambertian", "--env", s(&env), "--width", "32", "--height", "32", "--spp", "4"];
    let mut a = base.to_vec();
    a.extend_from_slice(&["--out", s(&auto)]);
    let o = brdfkit(&a);
    assert!(o.status.success());
    let note = String::from_utf8_lossy(&o.stderr);
    // log2(0.18 / 0.01) = 4.17 stops.
    assert!(note.contains("exposure +4.17 stops"), "{note}");
    let mut q = a.clone();
    q.push("--quiet");
    assert!(brdfkit(&q).stderr.is_empty());
    let mut f = base.to_vec();
    f.extend_from_slice(&["--exposure", "0", "--out", s(&fixed)]);
    assert!(brdfkit(&f).stderr.is_empty(), "no note when --exposure is given");
    let centre = |p: &std::path::Path| {
        let (w, h, px) = brdfkit_render::image::decode_png_rgb8(&std::fs::read(p).unwrap()).unwrap();
        px[3 * (w * (h / 2) + w / 2)] as i32
    };
    let (ca, cf) = (centre(&auto), centre(&fixed));
    assert!(cf < 40 && ca > 80, "centre of the sphere: {ca} exposed automatically, {cf} at 0 stops");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn synth_says_what_it_will_write() {
    let dir = temp_dir("conv-synth");
    let o = brdfkit(&["synth", "--count", "1", "--out", s(&dir.join("db"))]);
    assert!(o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("1 table of 35.0 MB each"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn clamp_bounds_every_sample() {
    // Under a uniform map of 1, a Lambertian sphere of reflectance 0.8 reflects 0.8; clamped at
    // 0.1 no pixel (a mean of clamped samples) exceeds 0.1.
    let dir = temp_dir("conv-clamp");
    let env = dir.join("one.exr");
    brdfkit_render::Image::filled(64, 32, [1.0; 3]).save(&env, 0.0, brdfkit_render::ToneMap::Clamp).unwrap();
    let peak = |extra: &[&str]| {
        let out = dir.join("x.exr");
        let mut a = vec!["render", "lambertian", "--env", s(&env), "--width", "16", "--height", "16", "--spp", "4"];
        a.extend_from_slice(extra);
        a.extend_from_slice(&["--no-background", "--out", s(&out)]);
        ok(&brdfkit(&a));
        let img = brdfkit_render::Image::read_exr(&out).unwrap();
        img.data.iter().flatten().fold(0f32, |m, v| m.max(*v))
    };
    let free = peak(&[]);
    let clamped = peak(&["--clamp", "0.1"]);
    assert!(free > 0.7, "{free}");
    assert!(clamped <= 0.1 + 1e-6 && clamped > 0.09, "{clamped}");
    one_line_error(&brdfkit(&["render", "lambertian", "--clamp", "-1", "--out", s(&dir.join("y.png"))]), "--clamp");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn gallery_fills_its_grid_with_measured_materials() {
    let dir = temp_dir("conv-gallery");
    let out = dir.join("g.exr");
    let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data");
    // Without data: a note, and the analytic models only (22 in 6 columns: 4 rows).
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_brdfkit"))
        .args(["gallery", "--cell", "16", "--spp", "1", "--out", s(&out)])
        .env("BRDFKIT_DATA", dir.join("none"))
        .output()
        .unwrap();
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("note: no measured data"));
    if !data.join("brdfs/cornell/garnet_red.brdf").is_file() {
        eprintln!("SKIPPED: the measured cells of the gallery (no {}): only the note was checked", data.display());
        return;
    }
    // With the Cornell data the last row is full: its last cell is a lit sphere, not black.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_brdfkit"))
        .args(["gallery", "--cell", "16", "--spp", "2", "--quiet", "--out", s(&out)])
        .env("BRDFKIT_DATA", &data)
        .output()
        .unwrap();
    assert!(o.status.success() && o.stderr.is_empty(), "{}", String::from_utf8_lossy(&o.stderr));
    let img = brdfkit_render::Image::read_exr(&out).unwrap();
    assert_eq!((img.width, img.height), (6 * 16, 4 * 16));
    let centre = img.data[(img.height - 8) * img.width + img.width - 8];
    assert!(centre.iter().any(|&v| v > 0.01), "the last cell is empty: {centre:?}");
    // A given measured file replaces the default ones.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_brdfkit"))
        .args(["gallery", "--cell", "16", "--spp", "1", "--quiet", "--measured", "/no/such.brdf", "--out", s(&out)])
        .output()
        .unwrap();
    one_line_error(&o, "--measured /no/such.brdf");
    std::fs::remove_dir_all(&dir).ok();
}
