//! Traits and navigation on a 25-material subset of merl-fits (every fourth line from the
//! fourth), chosen so that redness, diffuseness and glossiness each have at least 4 'yes' and 4
//! 'no' among its materials: moving along a trait changes the table the way the trait says.

mod common;

use brdfkit_datadriven::metrics::{AlbedoQuadrature, off_peak, peak, validity};
use brdfkit_datadriven::source::Source;
use brdfkit_datadriven::traits::{Labels, TraitSet, navigate};
use brdfkit_datadriven::{BuildOptions, Mapping, Model, Progress};

fn lum(c: [f64; 3]) -> f64 {
    0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
}

#[test]
fn navigation_along_traits_changes_the_table_in_the_traits_direction() {
    let dir = tempfile::tempdir().unwrap();
    let jsonl = common::subset(dir.path(), "m25.jsonl", |i| i % 4 == 3);
    let src = Source::open(&jsonl, &[]).unwrap();
    let (model, _) =
        Model::build(&src, &BuildOptions { mapping: Mapping::Nielsen, components: 24, embed: None }, &Progress::none())
            .unwrap();
    let labels_path = common::labels_for(dir.path(), &model.names);
    let labels = Labels::parse(&std::fs::read_to_string(&labels_path).unwrap(), "labels.csv", &model, false).unwrap();
    // Five features: with about twenty labelled materials a trait, more overfit (at ten, the
    // glossiness SVM separates the training set along the first component, the overall
    // albedo, and its direction no longer sharpens the highlight).
    let set = TraitSet::train(&model, &labels, 5, 1.0, &Progress::none()).unwrap();
    for t in &set.traits {
        if let Some(a) = t.loo_accuracy {
            assert!((0.0..=1.0).contains(&a), "{}: {a}", t.name);
        }
    }
    // The traits file round-trips and is checked against the model.
    let json = serde_json::to_string(&set).unwrap();
    let back = TraitSet::parse(&json, "t.json", &model).unwrap();
    for (a, b) in back.traits.iter().zip(&set.traits) {
        assert_eq!(a.name, b.name);
        for (x, y) in a.weights.iter().zip(&b.weights) {
            assert!((x - y).abs() <= 1e-12 * y.abs().max(1e-300), "{}: {x} against {y}", a.name);
        }
    }
    let quad = AlbedoQuadrature::of(&model);
    let red_fraction = |rho: &[f32]| {
        let a = quad.albedo(rho)[0];
        a[0] / (a[0] + a[1] + a[2])
    };
    let gloss = |rho: &[f32]| lum(peak(&model, rho));
    let diffuse = |rho: &[f32]| lum(off_peak(&model, rho)) / lum(peak(&model, rho));
    type Measure<'a> = &'a dyn Fn(&[f32]) -> f64;
    let cases: [(&str, &str, Measure); 3] = [
        ("glossiness", "peak luminance at theta_h = 0", &gloss),
        ("redness", "red fraction of the albedo at normal view", &red_fraction),
        ("diffuseness", "off-peak / peak luminance", &diffuse),
    ];
    let starts = ["gold-paint", "dark-blue-paint", "white-paint"];
    for (name, what, measure) in cases {
        let t = set.get(name).unwrap();
        for start in starts {
            let i = model.index_of(start).expect("a start material of the subset");
            let c0 = &model.coords_of(i)[..model.k];
            let m0 = measure(&model.decode(c0).unwrap());
            let up = navigate(&model, &set, t, c0, 2.0, 2, true).unwrap();
            let down = navigate(&model, &set, t, c0, -2.0, 2, true).unwrap();
            for s in up.iter().chain(&down) {
                let v = validity(&quad, &s.rho);
                assert!(v.valid, "{name} from {start}: an invalid step {v:?}");
            }
            let (mu, md) = (measure(&up[1].rho), measure(&down[1].rho));
            eprintln!("{name} from {start}: {what} {md:.5} (less) {m0:.5} (start) {mu:.5} (more)");
            assert!(mu > m0 && m0 > md, "{name} from {start}: {what} goes {md} -> {m0} -> {mu}");
            assert!(up[1].score > down[1].score);
        }
    }
}
