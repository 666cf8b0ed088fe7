//! Glossy materials within the bound: on the corpus teapot at 640x480 (long spans through
//! large highlights), for specular up to 1 and shininess up to 256, every method of the chip
//! stays within 1 LSB of its own method in f64, with identical coverage. With the power table
//! of the old spec (no interpolation, 48-bit s channel) specular 0.8, shininess 120 to 256 gave
//! 2 to 3 LSB here. `shadelsi_spec::budget` predicts the bound; this measures it.

use rayon::prelude::*;
use shadelsi_reference::RefMethod;
use shadelsi_setup::Method;
use shadelsi_spec::Spec;
use shadelsi_suite::corpus::{scene_path, TEST_SIZE};

#[test]
fn specular_and_shininess_sweep_stays_within_1lsb() {
    let spec = Spec::builtin();
    let base =
        shadelsi_scene::load(&scene_path("teapot", TEST_SIZE)).unwrap_or_else(|e| panic!("{e}"));
    let mut cases = Vec::new();
    for ks in [0.5, 0.8, 1.0] {
        for m in [1.0, 30.0, 120.0, 200.0, 256.0] {
            for method in Method::ALL {
                cases.push((ks, m, method));
            }
        }
    }
    let failures: Vec<String> = cases
        .par_iter()
        .filter_map(|&(ks, m, method)| {
            assert!(spec.within_1lsb(ks, m), "the budget promises ks {ks} m {m}");
            let mut sc = base.clone();
            sc.materials[0].specular = ks;
            sc.materials[0].shininess = m;
            let (d, r, _) = shadelsi_suite::compare(&spec, &sc, method, RefMethod::Same(method));
            let ok = d.within_1lsb() && r.status.errors == 0 && d.compared > 0;
            (!ok).then(|| {
                format!(
                    "specular {ks} shininess {m} {}: max {} LSB ({} pixels over 1 LSB), \
                     coverage mismatches {}, first {:?}",
                    method.name(),
                    d.max_abs,
                    d.over_1lsb,
                    d.coverage_mismatch,
                    d.first_mismatch
                )
            })
        })
        .collect();
    assert!(
        failures.is_empty(),
        "{} of {} glossy cases break the 1 LSB bound:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}
