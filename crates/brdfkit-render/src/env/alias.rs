//! Alias tables (Walker 1977) built by Vose's construction (1991): the discrete distributions
//! by which the environment picks a row of cells, then a cell in the row, in constant time.

/// An entry of an alias table: the probability of keeping this entry, else its alias.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub(crate) struct Alias {
    pub(crate) p: f32,
    pub(crate) alias: u32,
}

/// An entry of a row's alias table over its cells, in 32 bits: the alias column in the low
/// 16 bits, the probability of keeping this cell in units of 1/65535 in the high 16.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(transparent)]
pub(crate) struct CellAlias(pub(crate) u32);

/// The unit of `CellAlias` probabilities.
pub(crate) const CELL_P_UNIT: f64 = 65535.0;

impl CellAlias {
    /// The entry that keeps its cell with probability `p` (rounded to the unit), else picks
    /// column `alias`.
    pub(crate) fn new(p: f64, alias: u32) -> CellAlias {
        CellAlias(((p * CELL_P_UNIT).round() as u32) << 16 | alias)
    }
    #[inline]
    pub(crate) fn p(self) -> f64 {
        (self.0 >> 16) as f64 / CELL_P_UNIT
    }
    #[inline]
    pub(crate) fn alias(self) -> usize {
        (self.0 & 0xffff) as usize
    }
}

/// The probability with which an alias table picks each of its entries.
pub(crate) fn realised(n: usize, entry: impl Fn(usize) -> (f64, usize), out: &mut Vec<f64>) {
    out.clear();
    out.resize(n, 0.0);
    for i in 0..n {
        let (p, a) = entry(i);
        out[i] += p;
        out[a] += 1.0 - p;
    }
    let inv = 1.0 / n as f64;
    for v in out.iter_mut() {
        *v *= inv;
    }
}

/// Scratch space of `build_alias_into`.
#[derive(Default)]
pub(crate) struct AliasScratch {
    q: Vec<f64>,
    idx: Vec<u32>,
}

/// Walker's alias table (Walker 1977) for `weights`, into `table` (as long as `weights`), by
/// Vose's construction (1991): the entries below the mean are listed at the front and the
/// others at the back (without branches), then each small entry takes the remainder of its
/// probability from the current large one; a large entry that becomes small is paired next.
/// With `unit`, the probabilities are rounded to multiples of 1 / unit as they are set, and the
/// large entries give what the rounded values leave.
pub(crate) fn build_alias_into(weights: &[f64], table: &mut [Alias], unit: Option<f64>, scratch: &mut AliasScratch) {
    let n = weights.len();
    let total = sum(weights);
    for (i, t) in table.iter_mut().enumerate() {
        *t = Alias { p: 1.0, alias: i as u32 };
    }
    if !(total > 0.0) || n == 0 {
        // Never selected; any valid table will do.
        return;
    }
    let scale = n as f64 / total;
    let AliasScratch { q, idx } = scratch;
    q.clear();
    q.extend(weights.iter().map(|w| w * scale));
    idx.clear();
    idx.resize(n, 0);
    let (mut ns, mut nl) = (0usize, 0usize);
    for (k, &v) in q.iter().enumerate() {
        let small = v < 1.0;
        idx[ns] = k as u32;
        idx[n - 1 - nl] = k as u32;
        ns += small as usize;
        nl += !small as usize;
    }
    // Smalls are idx[..ns] in order, larges idx[ns..] from the back; `ql` is what remains of
    // the current large entry `l`.
    if ns == 0 || nl == 0 {
        return;
    }
    let round = |p: f64| match unit {
        Some(u) => (p * u).round().clamp(0.0, u) / u,
        None => p as f32 as f64,
    };
    let (mut si, mut li) = (1usize, n - 1);
    let mut c = idx[0] as usize;
    let mut l = idx[li] as usize;
    let mut ql = q[l];
    loop {
        let p = round(q[c]);
        table[c] = Alias { p: p as f32, alias: l as u32 };
        ql += p - 1.0;
        if ql < 1.0 {
            // The large entry is now small: it is paired next, with the following large one.
            q[l] = ql;
            c = l;
            if li == ns {
                break;
            }
            li -= 1;
            l = idx[li] as usize;
            ql = q[l];
        } else if si < ns {
            c = idx[si] as usize;
            si += 1;
        } else {
            break;
        }
    }
}

/// A sum in four interleaved parts (not bound by the latency of one chain of additions).
pub(crate) fn sum(v: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let chunks = v.chunks_exact(4);
    let rest: f64 = chunks.remainder().iter().sum();
    for c in chunks {
        for k in 0..4 {
            acc[k] += c[k];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + rest
}

#[cfg(test)]
mod tests {
    use super::*;
    use brdfkit::sampling::Sampler;

    #[test]
    fn alias_tables_realise_their_weights() {
        // The probability of each entry, p_i plus the remainders of the entries aliased to it,
        // over n, is its share of the weight.
        let mut s = Sampler::new(3, 4);
        for n in [1usize, 2, 3, 10, 1000] {
            for kind in 0..4 {
                let weights: Vec<f64> = (0..n)
                    .map(|i| match kind {
                        0 => 1.0,
                        1 => s.next_1d(),
                        2 => {
                            if i % 97 == 5 {
                                1000.0
                            } else {
                                s.next_1d() * 1e-3
                            }
                        }
                        _ => {
                            if i % 3 == 0 {
                                0.0
                            } else {
                                s.next_1d().powi(8)
                            }
                        }
                    })
                    .collect();
                let total: f64 = weights.iter().sum();
                if total == 0.0 {
                    continue;
                }
                for (unit, tol) in [(None, 1e-6), (Some(CELL_P_UNIT), 1e-4)] {
                    let mut table = vec![Alias { p: 0.0, alias: 0 }; n];
                    build_alias_into(&weights, &mut table, unit, &mut AliasScratch::default());
                    let mut prob = Vec::new();
                    realised(n, |i| (table[i].p as f64, table[i].alias as usize), &mut prob);
                    for i in 0..n {
                        let want = weights[i] / total;
                        assert!(
                            (prob[i] - want).abs() < tol * (1.0 + want * n as f64) / n as f64,
                            "n {n} kind {kind} unit {unit:?} entry {i}: {} vs {want}",
                            prob[i]
                        );
                    }
                }
            }
        }
    }
}
