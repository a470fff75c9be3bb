//! `brdfkit bench MATERIAL [--n N]`: throughput of batch evaluation on all cores.

use crate::common;
use anyhow::{Result, anyhow};
use brdfkit::TransportMode;
use brdfkit::sampling::{Sampler, sample_uniform_hemisphere};
use rayon::prelude::*;
use std::io::Write;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// Material: a .json/.toml file or inline JSON
    material: String,
    /// Number of (wo, wi) pairs, uniform on the upper hemisphere
    #[arg(long, default_value_t = 10_000_000)]
    n: usize,
    /// Timed repetitions (the median is reported)
    #[arg(long, default_value_t = 7)]
    reps: usize,
}

/// Pairs handed to one task.
const CHUNK: usize = 1 << 16;

pub fn run(a: Args) -> Result<()> {
    let (_, bsdf) = common::material(&a.material)?;
    if a.n == 0 || a.n > 500_000_000 {
        return Err(anyhow!("--n must be in [1, 500000000], got {}", a.n));
    }
    if a.reps == 0 || a.reps > 1000 {
        return Err(anyhow!("--reps must be in [1, 1000], got {}", a.reps));
    }
    let n = a.n;
    // Directions, structure of arrays, generated outside the timed region.
    let mut dirs: Vec<Vec<f32>> = (0..6).map(|_| vec![0f32; n]).collect();
    {
        let [ox, oy, oz, ix, iy, iz] = &mut dirs[..] else { unreachable!() };
        ox.par_chunks_mut(CHUNK)
            .zip(oy.par_chunks_mut(CHUNK))
            .zip(oz.par_chunks_mut(CHUNK))
            .zip(ix.par_chunks_mut(CHUNK))
            .zip(iy.par_chunks_mut(CHUNK))
            .zip(iz.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(c, (((((ox, oy), oz), ix), iy), iz))| {
                let mut s = Sampler::new(7, c as u64);
                for k in 0..ox.len() {
                    let o = sample_uniform_hemisphere(s.next_2d());
                    let i = sample_uniform_hemisphere(s.next_2d());
                    (ox[k], oy[k], oz[k]) = (o.x as f32, o.y as f32, o.z as f32);
                    (ix[k], iy[k], iz[k]) = (i.x as f32, i.y as f32, i.z as f32);
                }
            });
    }
    let mut outs: Vec<Vec<f32>> = (0..3).map(|_| vec![0f32; n]).collect();
    let pass = |outs: &mut Vec<Vec<f32>>| {
        let [r, g, b] = &mut outs[..] else { unreachable!() };
        r.par_chunks_mut(CHUNK).zip(g.par_chunks_mut(CHUNK)).zip(b.par_chunks_mut(CHUNK)).enumerate().for_each(
            |(c, ((r, g), b))| {
                let lo = c * CHUNK;
                let hi = lo + r.len();
                let wo = [&dirs[0][lo..hi], &dirs[1][lo..hi], &dirs[2][lo..hi]];
                let wi = [&dirs[3][lo..hi], &dirs[4][lo..hi], &dirs[5][lo..hi]];
                bsdf.f_batch(wo, wi, TransportMode::Radiance, [r, g, b]);
            },
        );
    };
    pass(&mut outs); // warm-up
    let mut rates = Vec::with_capacity(a.reps);
    for _ in 0..a.reps {
        let t = Instant::now();
        pass(&mut outs);
        rates.push(n as f64 / t.elapsed().as_secs_f64());
    }
    rates.sort_by(|x, y| x.partial_cmp(y).unwrap_or(std::cmp::Ordering::Equal));
    let median = rates[rates.len() / 2];
    let best = rates[rates.len() - 1];
    let checksum: f64 = outs.iter().map(|v| v.iter().map(|&x| x as f64).sum::<f64>()).sum();
    let mut out = common::stdout();
    writeln!(out, "evals_per_second: {median:.4e}")?;
    writeln!(out, "best_evals_per_second: {best:.4e}")?;
    writeln!(out, "pairs: {n}")?;
    writeln!(out, "repetitions: {}", a.reps)?;
    writeln!(out, "threads: {}", rayon::current_num_threads())?;
    writeln!(out, "path: {}", brdfkit::batch::path_name(&bsdf))?;
    writeln!(out, "checksum: {checksum:.6e}")?;
    common::flush(out)
}
