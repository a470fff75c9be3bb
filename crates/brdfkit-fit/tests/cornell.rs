//! The real Cornell measurements (../shared/data/brdfs/cornell): a two-lobe template fits each
//! well below the best Lambertian, every sample is used, and the fits pass the validation suite.

use brdfkit::material::MaterialDesc;
use brdfkit::validation::{CheckOptions, check_bsdf};
use brdfkit_fit::{Data, FitOptions, Template, fit};

#[test]
fn two_lobe_fits_of_the_cornell_measurements_beat_lambert() {
    for name in ["acryl_blue", "garnet_red", "krylon_blue"] {
        let path = format!("../../../shared/data/brdfs/cornell/{name}.brdf");
        let data =
            Data::load(&path).unwrap_or_else(|e| panic!("{e} (the shared data beside the repository is needed)"));
        assert_eq!(data.kind, "cornell");
        assert_eq!(data.samples.len(), data.considered, "{name}: every sample is valid");
        let opts = FitOptions::default();
        let lambert = fit(&data, &Template::builtin("lambertian").unwrap(), &opts).unwrap();
        let mut best = f64::INFINITY;
        for t in ["ggx", "ward"] {
            let r = fit(&data, &Template::builtin(t).unwrap(), &opts).unwrap();
            println!("{name}: {t} {:.4e}, lambertian {:.4e}", r.error, lambert.error);
            assert!(r.error < lambert.error, "{name}: {t} {} vs lambertian {}", r.error, lambert.error);
            best = best.min(r.error);
            let bsdf = MaterialDesc::from_value(r.material.clone()).unwrap().build().unwrap();
            assert!(check_bsdf(&bsdf, &CheckOptions::quick()).passed(), "{name}: {t} fit fails the suite");
        }
        assert!(best < 0.5 * lambert.error, "{name}: best two-lobe {best} vs lambertian {}", lambert.error);
    }
}
