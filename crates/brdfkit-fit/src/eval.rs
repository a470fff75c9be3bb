//! Evaluating a material over a sample set through the batch path, `Bsdf::f_batch`, in
//! parallel chunks.
//!
//! A mix is evaluated one component at a time (each built as its own BSDF, its output scaled by
//! the component's weight and summed), so that a component with a vectorised kernel (today GGX)
//! takes it even when the mix as a whole would not.

use crate::FitError;
use crate::data::SampleSet;
use brdfkit::batch::f_batch_at;
use brdfkit::lanes::Level;
use brdfkit::material::MaterialDesc;
use brdfkit::{Bsdf, TransportMode};
use rayon::prelude::*;
use serde_json::Value;
use std::path::Path;

/// The fitter evaluates in f64 (the scalar level): f32 lanes err by about 1e-5 of a bright
/// specular peak, which biases a faint diffuse component beside a conductor by far more than the
/// table's own quantisation.
const PRECISION: Level = Level::Scalar;

/// Pairs handed to one task.
const CHUNK: usize = 4096;

/// A material ready to evaluate: weighted BSDFs whose sum is the material.
pub struct Evaluator {
    parts: Vec<([f32; 3], Bsdf)>,
}

fn weight_of(v: &Value) -> [f64; 3] {
    match v {
        Value::Array(a) if a.len() == 3 => [0, 1, 2].map(|i| a[i].as_f64().unwrap_or(0.0)),
        v => [v.as_f64().unwrap_or(0.0); 3],
    }
}

fn flatten(v: &Value, w: [f64; 3], out: &mut Vec<([f64; 3], Value)>) {
    if v["type"] == "mix"
        && let Some(cs) = v["components"].as_array()
    {
        for c in cs {
            let cw = weight_of(&c["weight"]);
            flatten(&c["bsdf"], [w[0] * cw[0], w[1] * cw[1], w[2] * cw[2]], out);
        }
        return;
    }
    out.push((w, v.clone()));
}

impl Evaluator {
    /// Validate and build a description (the whole of it first, for the schema's errors).
    pub fn new(v: &Value, base: Option<&Path>) -> Result<Evaluator, FitError> {
        let desc = MaterialDesc::from_value(v.clone()).map_err(|e| FitError::new(e.to_string()))?;
        desc.build_with_base(base).map_err(|e| FitError::new(e.to_string()))?;
        let v = desc.to_value();
        let mut flat = Vec::new();
        flatten(&v, [1.0; 3], &mut flat);
        let mut parts = Vec::with_capacity(flat.len());
        for (w, c) in flat {
            if w.iter().all(|x| *x == 0.0) {
                continue;
            }
            let b = MaterialDesc::from_value(c)
                .and_then(|d| d.build_with_base(base))
                .map_err(|e| FitError::new(e.to_string()))?;
            parts.push((w.map(|x| x as f32), b));
        }
        Ok(Evaluator { parts })
    }

    /// The weighted BSDFs whose sum is the material.
    pub fn parts(&self) -> &[([f32; 3], Bsdf)] {
        &self.parts
    }

    /// f at every sample, per channel.
    pub fn eval(&self, s: &SampleSet) -> [Vec<f32>; 3] {
        let n = s.len();
        let mut out = [vec![0f32; n], vec![0f32; n], vec![0f32; n]];
        let [r, g, b] = &mut out;
        r.par_chunks_mut(CHUNK).zip(g.par_chunks_mut(CHUNK)).zip(b.par_chunks_mut(CHUNK)).enumerate().for_each(
            |(c, ((r, g), b))| {
                let lo = c * CHUNK;
                let hi = lo + r.len();
                let wo = [&s.wo[0][lo..hi], &s.wo[1][lo..hi], &s.wo[2][lo..hi]];
                let wi = [&s.wi[0][lo..hi], &s.wi[1][lo..hi], &s.wi[2][lo..hi]];
                if let [(w, bsdf)] = self.parts.as_slice()
                    && *w == [1.0; 3]
                {
                    f_batch_at(bsdf, PRECISION, wo, wi, TransportMode::Radiance, [r, g, b]);
                    return;
                }
                let m = r.len();
                let mut t = [vec![0f32; m], vec![0f32; m], vec![0f32; m]];
                for (w, bsdf) in &self.parts {
                    let [tr, tg, tb] = &mut t;
                    f_batch_at(bsdf, PRECISION, wo, wi, TransportMode::Radiance, [tr, tg, tb]);
                    for k in 0..m {
                        r[k] += w[0] * tr[k];
                        g[k] += w[1] * tg[k];
                        b[k] += w[2] * tb[k];
                    }
                }
            },
        );
        out
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;
    use crate::data::Data;
    use serde_json::json;

    #[test]
    fn a_mix_by_components_equals_the_whole() {
        let v = json!({"type":"mix","components":[
            {"weight":[0.5,0.7,1.0],"bsdf":{"type":"lambertian","reflectance":[0.2,0.4,0.6]}},
            {"weight":0.8,"bsdf":{"type":"mix","components":[{"weight":0.5,"bsdf":{"type":"microfacet","distribution":{"type":"ggx","alpha":0.3},"fresnel":{"type":"dielectric","eta":1.5}}}]}}]});
        let bsdf = MaterialDesc::from_value(v.clone()).unwrap().build().unwrap();
        let d = Data::from_material(&bsdf, v.clone(), None, "m".into());
        let s = d.samples.subsample(5000);
        let e = Evaluator::new(&v, None).unwrap();
        assert_eq!(e.parts.len(), 2);
        let f = e.eval(&s);
        for k in 0..s.len() {
            for c in 0..3 {
                let want = s.value[c][k];
                assert!((f[c][k] as f64 - want).abs() <= 1e-4 * want + 1e-6, "{} vs {want}", f[c][k]);
            }
        }
    }
}
