//! Traits: one linear SVM a perceptual trait on the materials' coordinates (Matusik et al. 2003,
//! section 6), classification, and navigation along a trait's direction.
//!
//! A trait is trained when it has at least one `yes` and one `no`; its leave-one-out accuracy
//! predicts each labelled material from an SVM trained on the others (when the others hold one
//! class only, the prediction is that class).
//!
//! Features: the first `components` coordinates, each divided by the database's standard
//! deviation along it (s_i / sqrt(N - 1)). A trait's SVM (linfa-svm, linear kernel, C-SVC with
//! the classes weighted inversely to their counts) separates the materials labelled `yes` from
//! those labelled `no`; `unclear` ones are left out. Its decision function f(c) = w . (c / sd) + b
//! is recovered from the fitted machine (exact for a linear kernel) and stored in TRAITS.json.
//!
//! Navigation: a step moves the coordinates along the gradient of f, by amount / steps in units
//! of f (so `--amount 2` crosses the margin from -1 to +1), then keeps the result a valid BRDF:
//! optionally projected onto the data's manifold (through the embedding's encoder and decoder),
//! decoded, negative values clamped to 0, and scaled down where the albedo exceeds 1
//! at some viewing angle; the valid table's coordinates start the next step.

use crate::metrics::AlbedoQuadrature;
use crate::model::Model;
use crate::{Error, Result};
use linfa::prelude::*;
use serde::{Deserialize, Serialize};

/// A label of a material for a trait.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Label {
    Yes,
    No,
    Unclear,
}

/// The 16 traits of Matusik et al. 2003.
pub const KNOWN_TRAITS: [&str; 16] = [
    "redness",
    "greenness",
    "blueness",
    "specularness",
    "diffuseness",
    "glossiness",
    "metallic-like",
    "plastic-like",
    "roughness",
    "silverness",
    "gold-like",
    "fabric-like",
    "acrylic-like",
    "greasiness",
    "dustiness",
    "rubber-like",
];

/// LABELS.csv: materials x traits.
#[derive(Clone, Debug)]
pub struct Labels {
    pub traits: Vec<String>,
    /// (material index in the model, one label a trait).
    pub rows: Vec<(usize, Vec<Label>)>,
}

impl Labels {
    /// Parse a label file against the model's materials. Trait names must be among
    /// [`KNOWN_TRAITS`] unless `custom` is set.
    pub fn parse(text: &str, name: &str, model: &Model, custom: bool) -> Result<Labels> {
        let mut lines =
            text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
        let (_, header) = lines
            .next()
            .ok_or_else(|| Error::new(format!("'{name}' is empty (needs a header material,trait1,...)")))?;
        let cols: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
        if cols.first().map(|s| s.as_str()) != Some("material") || cols.len() < 2 {
            return Err(Error::new(format!("'{name}': the header must be material,trait1,trait2,..., got '{header}'")));
        }
        let traits: Vec<String> = cols[1..].to_vec();
        for (i, t) in traits.iter().enumerate() {
            if t.is_empty() {
                return Err(Error::new(format!("'{name}': trait {} of the header has no name", i + 1)));
            }
            if !custom && !KNOWN_TRAITS.contains(&t.as_str()) {
                return Err(Error::new(format!(
                    "'{name}': unknown trait '{t}' in the header (the traits of Matusik et al. 2003 are {}; --custom-traits accepts any name)",
                    KNOWN_TRAITS.join(", ")
                )));
            }
            if traits[..i].contains(t) {
                return Err(Error::new(format!("'{name}': the trait '{t}' appears twice in the header")));
            }
        }
        let mut rows: Vec<(usize, Vec<Label>)> = Vec::new();
        for (ln, line) in lines {
            let at = format!("'{name}' line {}", ln + 1);
            let cells: Vec<&str> = line.split(',').map(|s| s.trim()).collect();
            if cells.len() != cols.len() {
                return Err(Error::new(format!("{at}: {} fields, the header has {}", cells.len(), cols.len())));
            }
            let mat = cells[0];
            let idx = model.index_of(mat).ok_or_else(|| {
                Error::new(format!("{at}: unknown material '{mat}' (not one of the model's {} materials)", model.n()))
            })?;
            if rows.iter().any(|(i, _)| *i == idx) {
                return Err(Error::new(format!("{at}: the material '{mat}' appears twice")));
            }
            let labels = cells[1..]
                .iter()
                .zip(&traits)
                .map(|(c, t)| match c.to_ascii_lowercase().as_str() {
                    "yes" => Ok(Label::Yes),
                    "no" => Ok(Label::No),
                    "unclear" | "" => Ok(Label::Unclear),
                    other => Err(Error::new(format!("{at}: '{other}' for trait '{t}' (must be yes, no or unclear)"))),
                })
                .collect::<Result<Vec<_>>>()?;
            rows.push((idx, labels));
        }
        if rows.is_empty() {
            return Err(Error::new(format!("'{name}' labels no material")));
        }
        Ok(Labels { traits, rows })
    }
}

/// One trained trait.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Trait {
    pub name: String,
    pub yes: usize,
    pub no: usize,
    /// w (on standardised features) and b of f(c) = w . (c / sd) + b; empty when not trained.
    pub weights: Vec<f64>,
    pub bias: f64,
    /// Leave-one-out accuracy over the labelled materials (None when not trained).
    pub loo_accuracy: Option<f64>,
    /// Why it was not trained.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub untrained: Option<String>,
}

/// TRAITS.json.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct TraitSet {
    pub format: String,
    /// The model's materials, to check TRAITS.json belongs to the model used with it.
    pub materials: Vec<String>,
    pub components: usize,
    /// The standard deviation of each feature.
    pub scale: Vec<f64>,
    pub c: f64,
    pub traits: Vec<Trait>,
}

pub const TRAITS_FORMAT: &str = "brdfkit-traits-1";

/// Features of coordinates: the first `k`, standardised.
fn features(c: &[f64], scale: &[f64]) -> Vec<f64> {
    c.iter().zip(scale).map(|(v, s)| v / s).collect()
}

/// Fit one linear SVM; returns (w, b).
fn fit_svm(x: &[Vec<f64>], y: &[bool], c: f64) -> Result<(Vec<f64>, f64)> {
    let k = x[0].len();
    let n = x.len();
    let arr = ndarray::Array2::from_shape_fn((n, k), |(i, j)| x[i][j]);
    let targets = ndarray::Array1::from_iter(y.iter().copied());
    let (np, nn) = (y.iter().filter(|&&b| b).count(), y.iter().filter(|&&b| !b).count());
    let ds = linfa::Dataset::new(arr, targets);
    let cp = c * n as f64 / (2.0 * np as f64);
    let cn = c * n as f64 / (2.0 * nn as f64);
    let svm = linfa_svm::Svm::<f64, bool>::params()
        .linear_kernel()
        .pos_neg_weights(cp, cn)
        .fit(&ds)
        .map_err(|e| Error::new(format!("SVM: {e}")))?;
    let zero = ndarray::Array1::<f64>::zeros(k);
    let s0 = svm.weighted_sum(&zero);
    let w: Vec<f64> = (0..k)
        .map(|j| {
            let mut e = ndarray::Array1::<f64>::zeros(k);
            e[j] = 1.0;
            svm.weighted_sum(&e) - s0
        })
        .collect();
    let b = s0 - svm.rho;
    if w.iter().any(|v| !v.is_finite()) || !b.is_finite() {
        return Err(Error::new("SVM: non-finite solution"));
    }
    Ok((w, b))
}

fn decision(w: &[f64], b: f64, f: &[f64]) -> f64 {
    w.iter().zip(f).map(|(a, x)| a * x).sum::<f64>() + b
}

impl TraitSet {
    /// Train every trait of `labels` on the model's first `components` coordinates.
    pub fn train(
        model: &Model,
        labels: &Labels,
        components: usize,
        c: f64,
        progress: &crate::Progress,
    ) -> Result<TraitSet> {
        let k = components.min(model.rank());
        if k == 0 {
            return Err(Error::new("--components must be at least 1"));
        }
        if !(c > 0.0 && c.is_finite()) {
            return Err(Error::new(format!("--c must be a positive number, got {c}")));
        }
        let n = model.n() as f64;
        let scale: Vec<f64> = model.singular_values[..k].iter().map(|s| (s / (n - 1.0).sqrt()).max(1e-12)).collect();
        (progress.start)("traits", labels.traits.len() as u64);
        let traits: Vec<Trait> = {
            use rayon::prelude::*;
            labels
                .traits
                .par_iter()
                .enumerate()
                .map(|(t, name)| {
                    let mut x = Vec::new();
                    let mut y = Vec::new();
                    for (idx, labs) in &labels.rows {
                        match labs[t] {
                            Label::Yes | Label::No => {
                                x.push(features(&model.coords_of(*idx)[..k], &scale));
                                y.push(labs[t] == Label::Yes);
                            }
                            Label::Unclear => {}
                        }
                    }
                    let yes = y.iter().filter(|&&b| b).count();
                    let no = y.len() - yes;
                    let r = if yes < 1 || no < 1 {
                        Trait {
                            name: name.clone(),
                            yes,
                            no,
                            weights: vec![],
                            bias: 0.0,
                            loo_accuracy: None,
                            untrained: Some(format!("needs at least one 'yes' and one 'no' (has {yes} and {no})")),
                        }
                    } else {
                        match fit_svm(&x, &y, c) {
                            Ok((w, b)) => {
                                let mut right = 0;
                                for h in 0..x.len() {
                                    let xt: Vec<Vec<f64>> =
                                        (0..x.len()).filter(|&i| i != h).map(|i| x[i].clone()).collect();
                                    let yt: Vec<bool> = (0..y.len()).filter(|&i| i != h).map(|i| y[i]).collect();
                                    // Without the held-out material one class may be empty:
                                    // then the prediction is the class that is left.
                                    let ok = if yt.iter().all(|&v| v) || yt.iter().all(|&v| !v) {
                                        yt[0] == y[h]
                                    } else {
                                        match fit_svm(&xt, &yt, c) {
                                            Ok((wt, bt)) => (decision(&wt, bt, &x[h]) >= 0.0) == y[h],
                                            Err(_) => false,
                                        }
                                    };
                                    right += ok as usize;
                                }
                                Trait {
                                    name: name.clone(),
                                    yes,
                                    no,
                                    weights: w,
                                    bias: b,
                                    loo_accuracy: Some(right as f64 / x.len() as f64),
                                    untrained: None,
                                }
                            }
                            Err(e) => Trait {
                                name: name.clone(),
                                yes,
                                no,
                                weights: vec![],
                                bias: 0.0,
                                loo_accuracy: None,
                                untrained: Some(e.0),
                            },
                        }
                    };
                    (progress.inc)(1);
                    r
                })
                .collect()
        };
        Ok(TraitSet { format: TRAITS_FORMAT.into(), materials: model.names.clone(), components: k, scale, c, traits })
    }

    /// Read TRAITS.json and check it against the model.
    pub fn parse(text: &str, name: &str, model: &Model) -> Result<TraitSet> {
        let t: TraitSet =
            serde_json::from_str(text).map_err(|e| Error::new(format!("'{name}': not a traits file: {e}")))?;
        if t.format != TRAITS_FORMAT {
            return Err(Error::new(format!("'{name}': format '{}', expected '{TRAITS_FORMAT}'", t.format)));
        }
        if t.materials != model.names {
            return Err(Error::new(format!("'{name}' was trained on another model (its materials differ)")));
        }
        if t.components == 0 || t.components > model.rank() || t.scale.len() != t.components {
            return Err(Error::new(format!("'{name}': {} components do not fit the model", t.components)));
        }
        for tr in &t.traits {
            if tr.untrained.is_none() && (tr.weights.len() != t.components || tr.weights.iter().any(|v| !v.is_finite()))
            {
                return Err(Error::new(format!("'{name}': trait '{}' has bad weights", tr.name)));
            }
        }
        Ok(t)
    }

    /// The trait named `name`, trained.
    pub fn get(&self, name: &str) -> Result<&Trait> {
        let t = self.traits.iter().find(|t| t.name == name).ok_or_else(|| {
            let names: Vec<&str> = self.traits.iter().map(|t| t.name.as_str()).collect();
            Error::new(format!("unknown trait '{name}' (known: {})", names.join(", ")))
        })?;
        if let Some(why) = &t.untrained {
            return Err(Error::new(format!("the trait '{name}' has no SVM: {why}")));
        }
        Ok(t)
    }

    /// f(c) of a trait for coordinates `c` (at least `components` long).
    pub fn score(&self, t: &Trait, c: &[f64]) -> f64 {
        decision(&t.weights, t.bias, &features(&c[..self.components], &self.scale))
    }

    /// The decision value f(c) of every trained trait for a table's BRDF values at the model's
    /// bins (`brdfkit db classify`), in the set's order: positive where the trait is present.
    pub fn classify<'a>(&'a self, model: &Model, rho: &[f32]) -> Result<Vec<(&'a Trait, f64)>> {
        let mut c = model.project_mapped(&model.map(rho), model.k)?;
        c.resize(model.rank(), 0.0);
        Ok(self.traits.iter().filter(|t| t.untrained.is_none()).map(|t| (t, self.score(t, &c))).collect())
    }

    /// The gradient of f in coordinate space (length `components`).
    pub fn gradient(&self, t: &Trait) -> Vec<f64> {
        t.weights.iter().zip(&self.scale).map(|(w, s)| w / s).collect()
    }
}

/// One step of a navigation.
pub struct Step {
    pub coords: Vec<f64>,
    /// BRDF values at the model's bins (valid).
    pub rho: Vec<f32>,
    pub score: f64,
    pub max_albedo: f64,
    /// The factor the table was scaled by to keep its albedo at most 1 (1: none).
    pub energy_scale: f64,
    pub clamped_negative: usize,
}

/// Make BRDF values valid: clamp negatives, scale down to albedo 1. Returns the counts.
pub fn make_valid(quad: &AlbedoQuadrature, rho: &mut [f32]) -> (usize, f64, f64) {
    let mut neg = 0;
    for v in rho.iter_mut() {
        if *v < 0.0 || !v.is_finite() {
            *v = 0.0;
            neg += 1;
        }
    }
    let a = quad.max_albedo(rho);
    let mut scale = 1.0;
    if a > 1.0 {
        scale = 1.0 / a;
        for v in rho.iter_mut() {
            *v = (*v as f64 * scale) as f32;
        }
    }
    (neg, quad.max_albedo(rho), scale)
}

/// Move coordinates `start` (length K) along trait `t` by `amount` in `steps` steps (see the
/// module docs). With `manifold` and an embedding, each step is projected through it.
pub fn navigate(
    model: &Model,
    set: &TraitSet,
    t: &Trait,
    start: &[f64],
    amount: f64,
    steps: usize,
    manifold: bool,
) -> Result<Vec<Step>> {
    if !amount.is_finite() {
        return Err(Error::new("--amount must be a finite number"));
    }
    if steps == 0 || steps > 1000 {
        return Err(Error::new(format!("--steps must be in [1, 1000], got {steps}")));
    }
    let quad = AlbedoQuadrature::of(model);
    let g = set.gradient(t);
    let g2: f64 = g.iter().map(|v| v * v).sum();
    if g2 <= 0.0 {
        return Err(Error::new(format!("the trait '{}' has a zero direction", t.name)));
    }
    let k = model.k;
    let mut c: Vec<f64> = start[..k].to_vec();
    let mut out = Vec::with_capacity(steps);
    for _ in 0..steps {
        let delta = amount / steps as f64;
        for (j, gj) in g.iter().enumerate() {
            if j < k {
                c[j] += delta * gj / g2;
            }
        }
        if manifold && let Some(e) = &model.embedding {
            c = e.decode(&e.encode(&c[..e.input_dim]));
            c.resize(k, 0.0);
        }
        let mut rho = model.unmap(&model.reconstruct_mapped(&c)?);
        let (neg, max_albedo, energy_scale) = make_valid(&quad, &mut rho);
        c = model.project_mapped(&model.map(&rho), k)?;
        let mut full = c.clone();
        full.resize(model.rank(), 0.0);
        out.push(Step {
            score: set.score(t, &full),
            coords: c.clone(),
            rho,
            max_albedo,
            energy_scale,
            clamped_negative: neg,
        });
    }
    Ok(out)
}
