//! The picture commands from outside: render, sweep, gallery, plot, slice and albedo --plot
//! write what they say, and bad input gives one line, exit code 2 and no file.

use brdfkit_render::Image;
use brdfkit_render::image::decode_png_rgb8;
use std::path::Path;
use std::process::Output;

mod common;
use common::*;

/// Non-zero exit (2), one line on stderr containing `needle`, and no file at `out`.
fn refused_without_file(o: &Output, needle: &str, out: &Path) {
    one_line_error(o, needle);
    assert!(!out.exists(), "a file was left at {}", out.display());
    let dir = out.parent().unwrap();
    if dir.is_dir() {
        let leftovers: Vec<_> = std::fs::read_dir(dir).unwrap().filter_map(|e| e.ok()).map(|e| e.file_name()).collect();
        assert!(
            leftovers.iter().all(|n| !n.to_string_lossy().contains(".tmp-")),
            "temporary files left: {leftovers:?}"
        );
    }
}

fn png(path: &Path) -> (usize, usize, Vec<u8>) {
    decode_png_rgb8(&std::fs::read(path).unwrap()).unwrap()
}

const GOLD: &str =
    r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.2},"fresnel":{"type":"conductor","material":"Au"}}"#;

#[test]
fn render_writes_png_and_exr() {
    let d = temp_dir("render");
    let p = d.join("a.png");
    ok(&brdfkit(&[
        "render",
        GOLD,
        "--width",
        "40",
        "--height",
        "30",
        "--spp",
        "4",
        "--out",
        p.to_str().unwrap(),
        "--quiet",
    ]));
    let (w, h, px) = png(&p);
    assert_eq!((w, h), (40, 30));
    // Gold: red above blue at the centre of the sphere.
    let c = (15 * 40 + 20) * 3;
    assert!(px[c] > px[c + 2], "centre pixel {:?}", &px[c..c + 3]);
    let e = d.join("a.exr");
    let light = "point:-3,3,5:50";
    ok(&brdfkit(&[
        "render",
        r#"{"type":"lambertian","reflectance":0.5}"#,
        "--integrator",
        "local",
        "--light",
        light,
        "--width",
        "16",
        "--height",
        "16",
        "--out",
        e.to_str().unwrap(),
    ]));
    let img = Image::read_exr(&e).unwrap();
    assert_eq!((img.width, img.height), (16, 16));
    assert_eq!(img.get(0, 0), [0.0; 3], "local shading has a black background by default");
    assert!(img.get(6, 6)[0] > 0.0, "the lit side faces the light, up and left");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn bad_input_gives_one_line_and_no_file() {
    let d = temp_dir("bad");
    let out = d.join("x.png");
    let o = out.to_str().unwrap();
    let m = r#"{"type":"lambertian","reflectance":0.5}"#;
    // Environment maps: missing, not lat-long, NaN pixels, not an EXR at all.
    refused_without_file(
        &brdfkit(&["render", m, "--env", "/nonexistent/env.exr", "--out", o]),
        "cannot read EXR",
        &out,
    );
    let square = d.join("square.exr");
    std::fs::write(&square, Image::filled(8, 8, [1.0; 3]).encode_exr().unwrap()).unwrap();
    refused_without_file(
        &brdfkit(&["render", m, "--env", square.to_str().unwrap(), "--out", o]),
        "twice as wide",
        &out,
    );
    let mut nan = Image::filled(8, 4, [1.0; 3]);
    nan.set(2, 1, [f32::NAN, 0.0, 0.0]);
    let nan_path = d.join("nan.exr");
    std::fs::write(&nan_path, nan.encode_exr().unwrap()).unwrap();
    refused_without_file(&brdfkit(&["render", m, "--env", nan_path.to_str().unwrap(), "--out", o]), "non-finite", &out);
    let junk = d.join("junk.exr");
    std::fs::write(&junk, b"not an exr file").unwrap();
    refused_without_file(
        &brdfkit(&["render", m, "--env", junk.to_str().unwrap(), "--out", o]),
        "cannot read EXR",
        &out,
    );
    // Sizes and sample counts.
    refused_without_file(&brdfkit(&["render", m, "--width", "0", "--out", o]), "[1, 65536]", &out);
    refused_without_file(&brdfkit(&["render", m, "--spp", "100000000", "--out", o]), "--spp", &out);
    refused_without_file(&brdfkit(&["render", m, "--spp", "0", "--out", o]), "--spp", &out);
    refused_without_file(
        &brdfkit(&["render", m, "--width", "16384", "--height", "16384", "--spp", "4096", "--out", o]),
        "limit",
        &out,
    );
    refused_without_file(&brdfkit(&["render", m, "--max-depth", "0", "--out", o]), "--max-depth", &out);
    // Outputs that cannot be written.
    let nodir = d.join("missing-dir").join("x.png");
    refused_without_file(&brdfkit(&["render", m, "--out", nodir.to_str().unwrap()]), "does not exist", &nodir);
    let bad_ext = d.join("x.jpg");
    refused_without_file(&brdfkit(&["render", m, "--out", bad_ext.to_str().unwrap()]), "must end in", &bad_ext);
    let dir_png = d.join("dir.png");
    std::fs::create_dir(&dir_png).unwrap();
    refused_without_file(&brdfkit(&["render", m, "--out", dir_png.to_str().unwrap()]), "it is a folder", &out);
    // Lights, integrators and sweeps.
    refused_without_file(&brdfkit(&["render", m, "--light", "spot:1,2,3:4", "--out", o]), "--light", &out);
    refused_without_file(&brdfkit(&["render", m, "--integrator", "bdpt", "--out", o]), "--integrator", &out);
    refused_without_file(&brdfkit(&["sweep", m, "--vary", "reflectance=-1,0.5", "--out", o]), "reflectance", &out);
    refused_without_file(&brdfkit(&["sweep", m, "--vary", "nothing=1", "--out", o]), "unknown field", &out);
    refused_without_file(
        &brdfkit(&["sweep", m, "--vary", "distribution.alpha=1", "--out", o]),
        "no field 'distribution'",
        &out,
    );
    refused_without_file(
        &brdfkit(&["plot", m, "--theta-i", "95", "--out", d.join("p.svg").to_str().unwrap()]),
        "--theta-i",
        &d.join("p.svg"),
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn gallery_and_sweep_write_labelled_grids() {
    let d = temp_dir("grids");
    let g = d.join("g.png");
    ok(&brdfkit(&["gallery", "--cell", "32", "--spp", "2", "--out", g.to_str().unwrap(), "--quiet"]));
    let (w, h, px) = png(&g);
    let rows = brdfkit::catalog::GALLERY.len().div_ceil(6);
    assert_eq!(w, 6 * 32);
    assert!(h > rows * 32, "label bands and title: {h}");
    // The first sphere (lambertian, orange-ish) is in the top-left cell, below the title band.
    assert!(px.chunks(3).filter(|p| p[0] > 200 && p[1] > 200 && p[2] > 200).count() > 100, "label text");
    let s = d.join("s.png");
    ok(&brdfkit(&[
        "sweep",
        r#"{"type":"blinn-phong","diffuse":0.2,"specular":0.5,"exponent":10}"#,
        "--vary",
        "exponent=1,10,100",
        "--integrator",
        "local",
        "--cell",
        "48",
        "--title",
        "exponents",
        "--out",
        s.to_str().unwrap(),
    ]));
    let (w, h, _) = png(&s);
    assert_eq!(w, 3 * 48);
    assert!(h > 48);
    let grid = d.join("grid.exr");
    ok(&brdfkit(&[
        "sweep",
        r#"{"type":"lambertian","reflectance":0.5}"#,
        "--vary",
        "reflectance=0.2,0.8",
        "--vary",
        "reflectance=[0.9,0.1,0.1],[0.1,0.1,0.9]",
        "--cell",
        "24",
        "--spp",
        "2",
        "--out",
        grid.to_str().unwrap(),
    ]));
    let img = Image::read_exr(&grid).unwrap();
    assert_eq!((img.width, img.height), (48, 48));
    // The second --vary sets the rows: red on top, blue below.
    let (top, bottom) = (img.get(12, 12), img.get(12, 36));
    assert!(top[0] > top[2] && bottom[2] > bottom[0], "{top:?} {bottom:?}");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn plot_slice_and_albedo_plot_write_pictures() {
    let d = temp_dir("plots");
    let (svg, pngp) = (d.join("p.svg"), d.join("p.png"));
    ok(&brdfkit(&[
        "plot",
        r#"{"type":"lambertian","reflectance":0.5}"#,
        GOLD,
        "--theta-i",
        "30",
        "--perpendicular",
        "--out",
        svg.to_str().unwrap(),
        "--out",
        pngp.to_str().unwrap(),
    ]));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.matches("<polyline").count() > 10);
    assert!(text.contains("lambertian") && text.contains("microfacet"), "legend names the materials");
    let (w, _, _) = png(&pngp);
    assert_eq!(w, 2 * 560, "two panels");
    let sl = d.join("s.png");
    ok(&brdfkit(&["slice", GOLD, "--size", "64", "--out", sl.to_str().unwrap()]));
    let (w, h, _) = png(&sl);
    assert!(w > 64 && h > 64);
    let sx = d.join("s.exr");
    ok(&brdfkit(&[
        "slice",
        r#"{"type":"lambertian","reflectance":0.5}"#,
        "--size",
        "16",
        "--out",
        sx.to_str().unwrap(),
    ]));
    let img = Image::read_exr(&sx).unwrap();
    // Bottom-left is theta_h = theta_d = 0: f = 0.5 / pi.
    assert!((img.get(0, 15)[0] as f64 - 0.5 / std::f64::consts::PI).abs() < 1e-6);
    let ap = d.join("a.svg");
    let o = brdfkit(&[
        "albedo",
        r#"{"type":"lambertian","reflectance":0.5}"#,
        "--samples",
        "1000",
        "--plot",
        ap.to_str().unwrap(),
    ]);
    ok(&o);
    assert!(std::fs::read_to_string(&ap).unwrap().contains("rho"));
    assert!(!o.stdout.is_empty(), "the table is still printed");
    std::fs::remove_dir_all(&d).unwrap();
}
