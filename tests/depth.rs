//! Depth near-ties: the reference forms depth keys with the chip's fixed-point arithmetic
//! (`shadelsi_reference::depth`, its own implementation of the hw-spec's depth rule), so the
//! model and the reference pick the same visible surface even where two surfaces are within a
//! fraction of a z-buffer step, and their z-buffers are equal key for key.

use rayon::prelude::*;
use shadelsi_reference::RefMethod;
use shadelsi_scene::ScreenScene;
use shadelsi_setup::{setup, Method, SetupOptions};
use shadelsi_spec::Spec;
use shadelsi_suite::corpus::{scene_path, MESHES, TEST_SIZE};

/// One z-buffer step at 24 bits.
const STEP: f64 = 1.0 / 16_777_216.0;

/// Two surfaces over the whole 64x64 frame (two triangles each), with depth planes
/// `za(x, y)` and `zb(x, y)` and different normals (so a wrong pick shows in the pixel).
fn two_surfaces(
    name: &str,
    za: impl Fn(f64, f64) -> f64,
    zb: impl Fn(f64, f64) -> f64,
) -> ScreenScene {
    let corners = [[-1.0, -1.0], [65.0, -1.0], [65.0, 65.0], [-1.0, 65.0]];
    let mut pos = Vec::new();
    for c in corners {
        pos.push(format!("[{}, {}, {:.17}]", c[0], c[1], za(c[0], c[1])));
    }
    for c in corners {
        pos.push(format!("[{}, {}, {:.17}]", c[0], c[1], zb(c[0], c[1])));
    }
    let na = "[0.0, 0.0, 1.0]";
    let nb = "[0.5, -0.3, 0.8]";
    let normals = [na, na, na, na, nb, nb, nb, nb].join(", ");
    let text = format!(
        r#"{{ "name": "{name}", "width": 64, "height": 64,
             "light": {{ "direction": [-0.4, 0.5, 0.77] }},
             "material": {{ "ambient": 0.08, "diffuse": 0.65, "specular": 0.5, "shininess": 30 }},
             "meshes": [ {{ "screen_triangles": {{
                 "positions": [{}], "normals": [{normals}],
                 "indices": [[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]] }} }} ] }}"#,
        pos.join(", ")
    );
    shadelsi_scene::parse(&text, &format!("{name}.json"), std::path::Path::new("."))
        .unwrap_or_else(|e| panic!("{e}"))
}

fn near_tie_scenes() -> Vec<ScreenScene> {
    vec![
        // Coplanar: the same plane, drawn twice (the later surface wins every tie).
        two_surfaces(
            "coplanar",
            |x, y| 0.5 + 3e-4 * x + 1e-4 * y,
            |x, y| 0.5 + 3e-4 * x + 1e-4 * y,
        ),
        // Crossing within a third of a step over the frame, offset by a tenth of a step.
        two_surfaces(
            "near-crossing",
            |x, _| 0.5 + 0.005 * STEP * x,
            |_, y| 0.5 + 0.1 * STEP + 0.004 * STEP * y,
        ),
        // Flat, a fifth of a step apart inside one step: exact keys tie (the later, farther
        // surface wins), the chip's start values round to different keys (the nearer wins).
        two_surfaces(
            "flat-split-step",
            |_, _| 0.5 + 0.6 * STEP,
            |_, _| 0.5 + 0.4 * STEP,
        ),
        // The same, gently sloped the other way, so the pick changes across the frame.
        two_surfaces(
            "sloped-split-step",
            |x, y| 0.5 + 0.55 * STEP + 0.01 * STEP * x - 0.003 * STEP * y,
            |x, _| 0.5 + 0.45 * STEP + 0.012 * STEP * x,
        ),
        // Parallel, a quarter step apart, sloped so keys change along the rows.
        two_surfaces(
            "near-parallel",
            |x, y| 0.3 + 0.7 * STEP * x + 0.2 * STEP * y,
            |x, y| 0.3 + 0.25 * STEP + 0.7 * STEP * x + 0.2 * STEP * y,
        ),
    ]
}

/// The model's z-buffer and the reference's keys are equal, and `compare --against same`
/// passes (coverage and 1 LSB).
fn check(spec: &Spec, sc: &ScreenScene, method: Method, against: RefMethod) -> Result<(), String> {
    let reference = shadelsi_reference::render(sc, against, spec);
    let s = setup(spec, sc, method, SetupOptions::default()).map_err(|e| e.to_string())?;
    let mut chip = shadelsi_hw::Chip::new(spec, sc.width, sc.height);
    shadelsi_hw::run(&mut chip, &s.words, &mut shadelsi_hw::NoProbe, None);
    let differ = chip
        .z_buffer()
        .iter()
        .zip(&reference.depth)
        .filter(|(a, b)| a != b)
        .count();
    let label = format!("{} {} against {}", sc.name, method.name(), against.name());
    if differ > 0 {
        return Err(format!(
            "{label}: {differ} z-buffer keys differ from the reference's"
        ));
    }
    if against == RefMethod::Same(method) {
        let (d, _, _) = shadelsi_suite::compare(spec, sc, method, against);
        if !d.within_1lsb() {
            return Err(format!(
                "{label}: max {} LSB, {} coverage mismatches, first {:?}",
                d.max_abs, d.coverage_mismatch, d.first_mismatch
            ));
        }
    }
    Ok(())
}

fn check_all(cases: Vec<(ScreenScene, Method, RefMethod)>) {
    let spec = Spec::builtin();
    let failures: Vec<String> = cases
        .par_iter()
        .filter_map(|(sc, m, a)| check(&spec, sc, *m, *a).err())
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn near_coplanar_surfaces_pick_the_chips_surface() {
    let mut cases = Vec::new();
    for sc in near_tie_scenes() {
        for m in Method::ALL {
            cases.push((sc.clone(), m, RefMethod::Same(m)));
            cases.push((sc.clone(), m, RefMethod::Phong));
        }
    }
    check_all(cases);
}

#[test]
fn reference_depth_keys_equal_the_models_on_every_scene() {
    let mut cases = Vec::new();
    for (name, _) in shadelsi_scene::builtin_list() {
        let sc = shadelsi_scene::builtin(name).expect("built-in scene");
        cases.push((sc.clone(), Method::KaiCubic, RefMethod::Phong));
        cases.push((sc, Method::Gouraud, RefMethod::Same(Method::Gouraud)));
    }
    for (name, _) in MESHES {
        let sc =
            shadelsi_scene::load(&scene_path(name, TEST_SIZE)).unwrap_or_else(|e| panic!("{e}"));
        cases.push((sc, Method::Bishop, RefMethod::Phong));
    }
    check_all(cases);
}
