//! Every lane type against f64, at every level this CPU has.

use super::*;

/// Evaluate `f` on the lanes of a level for every input and return the results.

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Op {
    Exp,
    Ln,
    Pow,
    PowPos,
    Sin,
    Cos,
    Atan2,
    Acos,
    Asin,
    Erf,
    Erfc,
    Gauss,
    Erfinv,
    Floor,
    Sqrt,
    Copysign,
    Gather,
}

const OPS: [Op; 17] = [
    Op::Exp,
    Op::Ln,
    Op::Pow,
    Op::PowPos,
    Op::Sin,
    Op::Cos,
    Op::Atan2,
    Op::Acos,
    Op::Asin,
    Op::Erf,
    Op::Erfc,
    Op::Gauss,
    Op::Erfinv,
    Op::Floor,
    Op::Sqrt,
    Op::Copysign,
    Op::Gather,
];

struct Eval<'a> {
    op: Op,
    xs: &'a [f64],
    ys: &'a [f64],
    table: &'a [f32],
}

impl Kernel for Eval<'_> {
    type Output = Vec<f64>;
    fn run<T: Real>(self) -> Vec<f64> {
        let n = self.xs.len();
        let mut out = Vec::with_capacity(n);
        let mut i = 0;
        while i < n {
            let x = T::from_fn(|l| self.xs[(i + l).min(n - 1)]);
            let y = T::from_fn(|l| self.ys[(i + l).min(n - 1)]);
            let v = match self.op {
                Op::Exp => x.exp(),
                Op::Ln => x.ln(),
                Op::Pow => x.powf(y),
                Op::PowPos => x.powf_pos(y),
                Op::Sin => x.sin_cos().0,
                Op::Cos => x.sin_cos().1,
                Op::Atan2 => x.atan2(y),
                Op::Acos => x.acos(),
                Op::Asin => x.asin(),
                Op::Erf => x.erf(),
                Op::Erfc => x.erfc(),
                // The exponential that `gauss_erfc` shares with its erfc, which must equal `erfc`.
                Op::Gauss => {
                    let (g, e) = x.gauss_erfc();
                    for l in 0..T::LANES {
                        let (a, b) = (e.lane(l), x.erfc().lane(l));
                        assert!(
                            a == b || (a.is_nan() && b.is_nan()),
                            "gauss_erfc({}) gives erfc {a}, erfc {b}",
                            x.lane(l)
                        );
                    }
                    g
                }
                Op::Erfinv => x.erfinv(),
                Op::Floor => x.floor(),
                Op::Sqrt => x.sqrt(),
                Op::Copysign => x.copysign(y),
                Op::Gather => T::gather(self.table, x),
            };
            for l in 0..T::LANES {
                if i + l < n {
                    out.push(v.lane(l));
                }
            }
            i += T::LANES;
        }
        out
    }
}

/// Inputs and the f32-precision tolerance (relative, with an absolute floor) of each function.
fn cases(op: Op) -> (Vec<f64>, Vec<f64>, f64, f64) {
    let lin =
        |a: f64, b: f64, n: usize| -> Vec<f64> { (0..n).map(|i| a + (b - a) * i as f64 / (n - 1) as f64).collect() };
    let mut s = crate::sampling::Sampler::new(5, 9);
    match op {
        Op::Exp => (lin(-110.0, 89.0, 20001), vec![0.0; 20001], 4e-7, 0.0),
        Op::Ln => {
            let xs: Vec<f64> = (0..20001).map(|i| 10f64.powf(-40.0 + 78.0 * i as f64 / 20000.0)).collect();
            let n = xs.len();
            (xs, vec![0.0; n], 2e-7, 3e-7)
        }
        Op::Pow => {
            let xs: Vec<f64> = (0..20000).map(|_| s.next_1d()).collect();
            let ys: Vec<f64> = (0..20000).map(|_| 200.0 * s.next_1d()).collect();
            (xs, ys, 1.5e-7, 1e-30)
        }
        // Positive bases over the range a Lafortune lobe's reaches (up to 3e3, and subnormal
        // ones), exponents to 1e3, with results from 0 to the overflow to infinity.
        Op::PowPos => {
            let mut xs: Vec<f64> = (0..20000).map(|i| 10f64.powf(-40.0 + 43.5 * i as f64 / 19999.0)).collect();
            let mut ys: Vec<f64> = (0..20000).map(|_| 3.0 * s.next_1d()).collect();
            xs.extend((0..20000).map(|_| 1.2 * s.next_1d() + 1e-6));
            ys.extend((0..20000).map(|_| 1e3 * s.next_1d()));
            (xs, ys, 1.5e-7, 1e-30)
        }
        Op::Sin | Op::Cos => (lin(-20.0, 20.0, 40001), vec![0.0; 40001], 0.0, 4e-7),
        Op::Atan2 => {
            let xs: Vec<f64> = (0..20000).map(|_| 4.0 * s.next_1d() - 2.0).collect();
            let ys: Vec<f64> = (0..20000).map(|_| 4.0 * s.next_1d() - 2.0).collect();
            (xs, ys, 0.0, 5e-7)
        }
        Op::Acos | Op::Asin => (lin(-1.0, 1.0, 20001), vec![0.0; 20001], 0.0, 6e-7),
        Op::Erf => (lin(-6.0, 6.0, 20001), vec![0.0; 20001], 4e-7, 1e-30),
        // With the infinities and NaN, which give 2, 0 and NaN (exp(-x^2): 0, 0, NaN).
        Op::Erfc | Op::Gauss => {
            let mut xs = lin(-6.0, 9.0, 20001);
            xs.extend([f64::INFINITY, f64::NEG_INFINITY, f64::NAN, 12.0, -12.0, 1e30]);
            let n = xs.len();
            (xs, vec![0.0; n], 4e-7, 1e-38)
        }
        Op::Erfinv => (lin(-0.999_999, 0.999_999, 20001), vec![0.0; 20001], 2e-6, 1e-30),
        Op::Floor => {
            (lin(-1e7, 1e7, 20001).into_iter().chain(lin(-3.0, 3.0, 2001)).collect(), vec![0.0; 22002], 0.0, 0.0)
        }
        Op::Sqrt => (lin(0.0, 1e6, 20001), vec![0.0; 20001], 1.2e-7, 0.0),
        Op::Copysign => (lin(-5.0, 5.0, 2001), lin(5.0, -5.0, 2001), 0.0, 0.0),
        Op::Gather => (lin(-3.0, 40.0, 44), vec![0.0; 44], 0.0, 0.0),
    }
}

fn reference(op: Op, x: f64, y: f64, table: &[f32]) -> f64 {
    match op {
        Op::Exp => x.exp(),
        Op::Ln => x.ln(),
        Op::Pow | Op::PowPos => x.powf(y),
        Op::Sin => x.sin(),
        Op::Cos => x.cos(),
        Op::Atan2 => x.atan2(y),
        Op::Acos => x.acos(),
        Op::Asin => x.asin(),
        Op::Erf => libm::erf(x),
        Op::Erfc => libm::erfc(x),
        Op::Gauss => (-x * x).exp(),
        Op::Erfinv => crate::math::erfinv(x),
        Op::Floor => x.floor(),
        Op::Sqrt => x.sqrt(),
        Op::Copysign => x.copysign(y),
        Op::Gather => table[(x.max(0.0) as usize).min(table.len() - 1)] as f64,
    }
}

#[test]
fn every_level_agrees_with_f64() {
    let levels = Level::available_levels();
    let missing: Vec<&str> = Level::ALL.iter().filter(|l| !l.available()).map(|l| l.name()).collect();
    eprintln!("lanes: testing levels {:?}; not on this CPU (not tested): {:?}", levels, missing);
    assert!(levels.len() >= 2, "only the scalar level is available: no SIMD level was tested");
    let table: Vec<f32> = (0..37).map(|i| (i * i) as f32 * 0.5).collect();
    for level in levels {
        for op in OPS {
            let (xs, ys, rel, abs) = cases(op);
            // Inputs are rounded to f32 for the lanes: compare against f64 of the rounded input.
            let lanes = level != Level::Scalar;
            let (xr, yr): (Vec<f64>, Vec<f64>) = if lanes {
                (xs.iter().map(|&v| v as f32 as f64).collect(), ys.iter().map(|&v| v as f32 as f64).collect())
            } else {
                (xs.clone(), ys.clone())
            };
            let got = dispatch(level, Eval { op, xs: &xr, ys: &yr, table: &table });
            let mut worst = 0.0f64;
            for k in 0..xs.len() {
                let want = reference(op, xr[k], yr[k], &table);
                let g = got[k];
                // exp flushes below the normal range rather than compute through subnormals.
                assert!(
                    !(lanes && matches!(op, Op::Exp)) || g == 0.0 || g >= f32::MIN_POSITIVE as f64,
                    "{level} exp({}) = {g} is subnormal",
                    xr[k]
                );
                let ok = if want.is_nan() {
                    g.is_nan()
                } else if want.is_infinite() || (lanes && want.abs() > f32::MAX as f64) {
                    g == want || (g.is_infinite() && g.signum() == want.signum())
                } else if lanes && want.abs() < f32::MIN_POSITIVE as f64 {
                    g.abs() <= f32::MIN_POSITIVE as f64
                } else {
                    let err = (g - want).abs();
                    // pow's error grows with |e ln x|, the rounding of the exponent it takes.
                    // erfc's with x^2, the rounding of the exponent of exp(-x^2).
                    let rel = match op {
                        Op::Pow | Op::PowPos => rel * (1.0 + (yr[k] * xr[k].ln()).abs()),
                        Op::Erfc | Op::Gauss => rel * (1.0 + (xr[k] * xr[k]).min(100.0)),
                        _ => rel,
                    };
                    let tol = if lanes { rel * want.abs() + abs.max(1e-300) } else { 1e-14 * want.abs() + 1e-300 };
                    worst = worst.max(err / (want.abs() + abs).max(1e-300));
                    err <= tol
                };
                assert!(ok, "{level} {op:?}({}, {}): {g} vs {want}", xr[k], yr[k]);
            }
            eprintln!("  {level:7} {op:?}: worst relative error {worst:.2e}");
        }
    }
}

#[test]
fn masks_and_selects() {
    struct K;
    impl Kernel for K {
        type Output = ();
        fn run<T: Real>(self) {
            let x = T::from_fn(|i| i as f64);
            let m = x.lt(T::c(2.0));
            assert!(m.any() && m.lane(0) && m.lane(1 % T::LANES.max(1)) == (T::LANES > 1 || true));
            assert_eq!(m.all(), T::LANES <= 2);
            let s = T::select(m, T::c(-1.0), x);
            for i in 0..T::LANES {
                assert_eq!(s.lane(i), if i < 2 { -1.0 } else { i as f64 });
            }
            assert!((!T::Mask::splat(false)).all() && T::Mask::splat(false).none());
            let nan = T::c(f64::NAN);
            assert!(nan.is_nan().all() && nan.is_finite().none());
            assert_eq!(nan.max(T::zero()).min(T::one()).lane(0), 0.0, "clamp maps NaN to the low end");
            assert!(T::c(f64::INFINITY).is_finite().none() && T::c(1e30).is_finite().all());
            let mut buf = vec![0.0f32; T::LANES];
            x.store(&mut buf);
            assert_eq!(T::load(&buf).lane(T::LANES - 1), (T::LANES - 1) as f64);
            // Every lane of a mask, the second register's lanes of a `Pair` included.
            assert_eq!(<T::Mask as Mask>::LANES, T::LANES);
            assert_eq!(<T::U as UInt>::LANES, T::LANES);
            for k in 0..T::LANES {
                let one = x.eq(T::c(k as f64));
                let lanes: Vec<bool> = (0..T::LANES).map(|i| one.lane(i)).collect();
                assert!(lanes.iter().enumerate().all(|(i, &b)| b == (i == k)), "lane {k} of {}", T::LANES);
                assert!(one.any() && (T::LANES == 1 || !one.all()));
                assert_eq!(T::U::iota().lane(k), k as u32);
            }
        }
    }
    for level in Level::available_levels() {
        dispatch(level, K);
    }
}

#[test]
fn rows_split_and_join_exactly_at_every_level() {
    struct K;
    impl Kernel for K {
        type Output = ();
        fn run<T: Real>(self) {
            let n = T::LANES;
            let rows: Vec<f32> = (0..3 * n).map(|k| k as f32 + 0.25).collect();
            let v = T::load_rows(&rows);
            for k in 0..n {
                for (j, c) in v.iter().enumerate() {
                    assert_eq!(c.lane(k), rows[3 * k + j] as f64, "component {j} of row {k} ({n} lanes)");
                }
            }
            let mut back = vec![0.0f32; 3 * n];
            T::store_rows(v, &mut back);
            assert_eq!(back, rows, "store_rows ({n} lanes)");
            // Non-temporal stores at every alignment of a float within 64 bytes (aligned ones
            // stream, others take plain stores).
            let mut buf = vec![[0.0f32; 16]; 4 + 3 * n / 16];
            let flat = buf.as_flattened_mut();
            let base = (64 - flat.as_ptr() as usize % 64) % 64 / 4;
            for at in base..base + 16 {
                flat.fill(-1.0);
                T::stream_rows(v, &mut flat[at..at + 3 * n]);
                #[cfg(target_arch = "x86_64")]
                // SAFETY: SSE is part of x86-64.
                unsafe {
                    std::arch::x86_64::_mm_sfence()
                };
                assert_eq!(&flat[at..at + 3 * n], &rows[..], "stream_rows at float {at} ({n} lanes)");
                assert!(flat[..at].iter().chain(&flat[at + 3 * n..]).all(|&x| x == -1.0), "stream_rows wrote outside");
            }
        }
    }
    for level in Level::available_levels() {
        dispatch(level, K);
    }
}

#[test]
fn level_names_parse_and_unknown_levels_are_refused() {
    assert_eq!(Level::parse("auto").unwrap(), Level::best());
    assert_eq!(Level::parse("scalar").unwrap(), Level::Scalar);
    for l in Level::ALL {
        match Level::parse(l.name()) {
            Ok(got) => assert!(l.available() && got == l),
            Err(e) => assert!(!l.available() && e.contains("cannot run"), "{e}"),
        }
    }
    let e = Level::parse("avx1024").unwrap_err();
    assert!(e.contains("unknown SIMD level `avx1024`"), "{e}");
}

/// Every operation of the integer lanes against `u32`, on the same inputs, at each level.
struct IntOps<'a> {
    a: &'a [u32],
    b: &'a [u32],
    table: &'a [u32],
    ftable: &'a [f32],
}

/// The results of one kind, lane by lane, over all inputs.
type IntResults = Vec<(&'static str, Vec<u64>)>;

impl Kernel for IntOps<'_> {
    type Output = IntResults;
    fn run<T: Real>(self) -> IntResults {
        let n = self.a.len();
        let names = [
            "add",
            "sub",
            "mul",
            "shr7",
            "shl13",
            "shr0",
            "eq",
            "lt",
            "min",
            "select",
            "mul_hi",
            "reverse",
            "gather",
            "gather_u",
            "from_u",
            "to_u",
            "unit",
            "iota",
            "and_or_xor_not",
            "from_mask",
        ];
        let mut out: IntResults = names.iter().map(|&s| (s, Vec::with_capacity(n))).collect();
        let mut i = 0;
        while i + T::LANES <= n {
            let a = T::U::load(&self.a[i..]);
            let b = T::U::load(&self.b[i..]);
            let small = a.shr(9);
            let f = T::from_u(small);
            for l in 0..T::LANES {
                let bit = |m: T::Mask| m.lane(l) as u64;
                let r: [u64; 20] = [
                    a.wrapping_add(b).lane(l) as u64,
                    a.wrapping_sub(b).lane(l) as u64,
                    a.wrapping_mul(b).lane(l) as u64,
                    a.shr(7).lane(l) as u64,
                    a.shl(13).lane(l) as u64,
                    a.shr(0).lane(l) as u64,
                    bit(a.eq(b) | a.shr(28).eq(b.shr(28))),
                    bit(a.lt(b)),
                    a.min(b).lane(l) as u64,
                    T::U::select(a.lt(b), a, b.shr(3)).lane(l) as u64,
                    a.mul_hi(b).lane(l) as u64,
                    a.reverse_bits().lane(l) as u64,
                    T::U::gather(self.table, a.shr(26)).lane(l) as u64,
                    T::gather_u(self.ftable, a.shr(26)).lane(l).to_bits(),
                    f.lane(l).to_bits(),
                    (f * T::c(0.5) + T::c(-3.0)).to_u().lane(l) as u64,
                    T::unit(a).lane(l).to_bits(),
                    T::U::iota().lane(l) as u64,
                    ((a & b) ^ (!a | b.shr(5))).lane(l) as u64,
                    T::U::from_mask(a.lt(b)).lane(l) as u64,
                ];
                for (k, v) in r.into_iter().enumerate() {
                    out[k].1.push(v);
                }
            }
            i += T::LANES;
        }
        out
    }
}

#[test]
fn integer_lanes_agree_with_u32_at_every_level() {
    let levels = Level::available_levels();
    let missing: Vec<&str> = Level::ALL.iter().filter(|l| !l.available()).map(|l| l.name()).collect();
    eprintln!("integer lanes: testing levels {:?}; not on this CPU (not tested): {:?}", levels, missing);
    assert!(levels.len() >= 2, "only the scalar level is available: no SIMD level was tested");
    let mut s = crate::sampling::Sampler::new(17, 3);
    let n = 4096;
    let mut word = || (s.next_1d() * 4_294_967_296.0) as u32;
    let mut a: Vec<u32> = (0..n).map(|_| word()).collect();
    let mut b: Vec<u32> = (0..n).map(|_| word()).collect();
    // Edge values: equal pairs, zero, all ones, the top bit.
    for (k, v) in [0u32, 1, u32::MAX, 0x8000_0000, 0x7fff_ffff, 0xffff, 0x1_0000].iter().enumerate() {
        a[k] = *v;
        b[k] = *v;
        a[100 + k] = *v;
        b[100 + k] = v.wrapping_add(1);
    }
    let table: Vec<u32> = (0..37u32).map(|i| i.wrapping_mul(0x9e37_79b9)).collect();
    let ftable: Vec<f32> = (0..37).map(|i| i as f32 * 0.25 - 1.0).collect();
    let want = dispatch(Level::Scalar, IntOps { a: &a, b: &b, table: &table, ftable: &ftable });
    for level in levels.into_iter().filter(|&l| l != Level::Scalar) {
        let got = dispatch(level, IntOps { a: &a, b: &b, table: &table, ftable: &ftable });
        for ((name, w), (_, g)) in want.iter().zip(&got) {
            for k in 0..n {
                let (w, g) = (w[k], g[k]);
                let ok = match *name {
                    // The lane index: 0 at one lane, k mod LANES at the level.
                    "iota" => g == (k % level.lanes()) as u64,
                    // Float results: f64 against f32 lanes, compared as values.
                    "gather_u" | "from_u" => f64::from_bits(w) == f64::from_bits(g),
                    "unit" => {
                        let (w, g) = (f64::from_bits(w), f64::from_bits(g));
                        // 24 leading bits in f32 lanes: below 1, within 2^-24 below.
                        g < 1.0 && g <= w && w - g < 1.0 / 16_777_216.0
                    }
                    _ => w == g,
                };
                assert!(ok, "{level} {name}: inputs ({:#x}, {:#x}): {g:#x} vs {w:#x}", a[k], b[k]);
            }
        }
        eprintln!("  {level:7}: {} integer operations agree on {n} inputs", want.len());
    }
    // The scalar level against the obvious formulas.
    for k in 0..n {
        let (x, y) = (a[k], b[k]);
        assert_eq!(want[10].1[k], (x as u64 * y as u64) >> 32);
        assert_eq!(want[11].1[k], x.reverse_bits() as u64);
        assert_eq!(want[8].1[k], Ord::min(x, y) as u64);
    }
}

#[test]
fn generic_mul_hi_and_reverse_bits_are_exact() {
    // The derived forms that levels without a native instruction use.
    #[derive(Clone, Copy, Debug)]
    struct W(u32);
    impl std::ops::BitAnd for W {
        type Output = W;
        fn bitand(self, o: W) -> W {
            W(self.0 & o.0)
        }
    }
    impl std::ops::BitOr for W {
        type Output = W;
        fn bitor(self, o: W) -> W {
            W(self.0 | o.0)
        }
    }
    impl std::ops::BitXor for W {
        type Output = W;
        fn bitxor(self, o: W) -> W {
            W(self.0 ^ o.0)
        }
    }
    impl std::ops::Not for W {
        type Output = W;
        fn not(self) -> W {
            W(!self.0)
        }
    }
    impl UInt for W {
        type Mask = bool;
        const LANES: usize = 1;
        fn splat(v: u32) -> W {
            W(v)
        }
        fn lane(self, _i: usize) -> u32 {
            self.0
        }
        fn iota() -> W {
            W(0)
        }
        fn load(s: &[u32]) -> W {
            W(s[0])
        }
        fn wrapping_add(self, o: W) -> W {
            W(self.0.wrapping_add(o.0))
        }
        fn wrapping_sub(self, o: W) -> W {
            W(self.0.wrapping_sub(o.0))
        }
        fn wrapping_mul(self, o: W) -> W {
            W(self.0.wrapping_mul(o.0))
        }
        fn shr(self, n: u32) -> W {
            W(self.0 >> n)
        }
        fn shl(self, n: u32) -> W {
            W(self.0 << n)
        }
        fn eq(self, o: W) -> bool {
            self.0 == o.0
        }
        fn lt(self, o: W) -> bool {
            self.0 < o.0
        }
        fn min(self, o: W) -> W {
            W(Ord::min(self.0, o.0))
        }
        fn select(m: bool, a: W, b: W) -> W {
            if m { a } else { b }
        }
        fn gather(table: &[u32], idx: W) -> W {
            W(table[idx.0 as usize])
        }
    }
    let mut s = crate::sampling::Sampler::new(4, 4);
    let mut vals: Vec<u32> = vec![0, 1, 0xffff, 0x1_0000, 0x7fff_ffff, 0x8000_0000, u32::MAX];
    vals.extend((0..2000).map(|_| (s.next_1d() * 4_294_967_296.0) as u32));
    for &x in &vals {
        assert_eq!(W(x).reverse_bits().0, x.reverse_bits());
        for &y in vals.iter().step_by(37) {
            assert_eq!(W(x).mul_hi(W(y)).0 as u64, (x as u64 * y as u64) >> 32, "{x:#x} {y:#x}");
        }
    }
}
