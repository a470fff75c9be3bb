//! Scratch: fit a template to a material tabulated in memory.
use brdfkit::TransportMode;
use brdfkit::material::MaterialDesc;
use brdfkit::measured::tabulate::tabulate_fn;
use brdfkit_fit::{Data, FitOptions, Template, fit};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let truth = &args[1];
    let tmpl = &args[2];
    let bsdf = MaterialDesc::from_json_str(truth).unwrap().build().unwrap();
    let t0 = std::time::Instant::now();
    let (table, _) = tabulate_fn(&|wo, wi| bsdf.f(wo, wi, TransportMode::Radiance));
    eprintln!("tabulated in {:.2}s", t0.elapsed().as_secs_f64());
    let data = Data::from_table(&table, "mem").unwrap();
    if std::env::var_os("BENCH").is_some() {
        bench_eval(&data, &serde_json::from_str(truth).unwrap());
        return;
    }
    let t = Template::load(tmpl).unwrap();
    let mut opts = FitOptions::default();
    if let Some(n) = args.get(3) {
        opts.fit_samples = n.parse().unwrap();
    }
    let r = fit(&data, &t, &opts).unwrap();
    println!("{}", serde_json::to_string_pretty(&r.to_json()).unwrap());
}

#[allow(dead_code)]
pub fn bench_eval(data: &Data, m: &serde_json::Value) {
    let s = data.samples.subsample(65536);
    let t0 = std::time::Instant::now();
    for _ in 0..10 {
        let _ = brdfkit_fit::eval::Evaluator::new(m, None).unwrap();
    }
    eprintln!("build: {:.3} ms", t0.elapsed().as_secs_f64() * 100.0);
    let ev = brdfkit_fit::eval::Evaluator::new(m, None).unwrap();
    let t0 = std::time::Instant::now();
    for _ in 0..10 {
        let _ = ev.eval(&s);
    }
    eprintln!("eval 65536: {:.3} ms", t0.elapsed().as_secs_f64() * 100.0);
}
