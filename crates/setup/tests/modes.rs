//! The host's mode choice per method and material (hw-spec README, "The four adders and the
//! modes").

use shadelsi_scene::Material;
use shadelsi_setup::{choose_mode, Method};
use shadelsi_spec::Spec;

fn material(specular: f64) -> Material {
    Material {
        ambient: 0.1,
        diffuse: 0.7,
        specular,
        shininess: 20.0,
        ramp: None,
    }
}

#[test]
fn modes_follow_method_and_specular_term() {
    let spec = Spec::builtin();
    let modes = spec.modes();
    let name = |m: Method, spec_term: f64| {
        choose_mode(&modes, m, &material(spec_term))
            .unwrap_or_else(|| panic!("no mode for {m}"))
            .name
            .clone()
    };
    for s in [0.0, 0.5] {
        assert_eq!(name(Method::Gouraud, s), "linear", "gouraud, specular {s}");
    }
    assert_eq!(name(Method::Bishop, 0.5), "quad2");
    assert_eq!(name(Method::KaiQuad, 0.5), "quad2");
    assert_eq!(name(Method::Bishop, 0.0), "quad1");
    assert_eq!(name(Method::KaiQuad, 0.0), "quad1");
    assert_eq!(name(Method::KaiCubic, 0.5), "cubic2");
    assert_eq!(name(Method::KaiSmooth, 0.5), "cubic2");
    assert_eq!(name(Method::KaiCubic, 0.0), "cubic1");
    assert_eq!(name(Method::KaiSmooth, 0.0), "cubic1");
    // Every chosen mode is at least as high in degree as the method and serves it (kai-adaptive
    // picks a mode per triangle: tests/adaptive.rs).
    for m in Method::ALL
        .into_iter()
        .filter(|m| !matches!(m, Method::KaiAdaptive(_)))
    {
        for s in [0.0, 0.5] {
            let mode = choose_mode(&modes, m, &material(s)).expect("mode");
            assert!(mode.degree >= m.degree(), "{m}: mode {}", mode.name);
            assert!(
                mode.methods.iter().any(|x| x == m.name()),
                "{m}: {}",
                mode.name
            );
            // The power table only where there is a specular term to look up.
            let want_table = m != Method::Gouraud && s > 0.0;
            assert_eq!(
                mode.specular_table, want_table,
                "{m}, specular {s}: mode {}",
                mode.name
            );
        }
    }
}
