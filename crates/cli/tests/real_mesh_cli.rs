//! The real-mesh workflow through the built binary: `render --rgb` uses the same ramps and
//! look-up as `reference --rgb`, `reference` defaults to exact Phong, the triangle counts are
//! printed, `scenes --bounds`, and an OBJ with normals on only some faces is reported.

use std::path::Path;
use std::process::{Command, Output};

use shadelsi_reference::{colourise, render, RefMethod};

fn shadelsi(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shadelsi"))
        .args(args)
        .output()
        .expect("run the shadelsi binary")
}

fn ok(o: &Output) -> String {
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(0), "stdout:\n{out}\nstderr:\n{err}");
    out + &err
}

fn png(p: &Path) -> (Vec<u8>, image::ColorType) {
    let img = image::open(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let t = img.color();
    (img.into_bytes(), t)
}

/// Two overlapping spheres with a ramp each, as in the built-in `two-materials`.
const TWO_RAMPS: &str = r#"{ "width": 160, "height": 120,
  "camera": { "fit": { "direction": [0.2, -0.1, -1], "fov_y_deg": 30 } },
  "light": { "direction": [-0.4, 0.5, 0.77] },
  "material": { "ambient": 0.1, "diffuse": 0.6, "specular": 0.4, "shininess": 20,
                "ramp": [[0, 0, 40], [40, 80, 200], [255, 255, 255]] },
  "materials": { "red": { "ambient": 0.1, "diffuse": 0.7, "specular": 0.3, "shininess": 8,
                          "ramp": [[30, 0, 0], [220, 40, 20]] } },
  "meshes": [ { "uv_sphere": { "radius": 1, "segments": 16, "rings": 8 }, "material": "red",
                "transform": { "translate": [-0.6, 0, -0.5] } },
              { "icosphere": { "radius": 0.8, "subdivisions": 2 },
                "transform": { "translate": [0.6, 0.1, 0.3] } } ] }"#;

#[test]
fn render_rgb_is_the_frame_buffer_through_the_reference_look_up() {
    let d = tempfile::tempdir().unwrap();
    let scene = d.path().join("two.json");
    std::fs::write(&scene, TWO_RAMPS).unwrap();
    let s = scene.to_str().unwrap();
    let grey = d.path().join("grey.png");
    let rgb = d.path().join("rgb.png");
    ok(&shadelsi(&[
        "render",
        "--scene",
        s,
        "--out",
        grey.to_str().unwrap(),
    ]));
    let out = ok(&shadelsi(&[
        "render",
        "--scene",
        s,
        "--rgb",
        "--out",
        rgb.to_str().unwrap(),
    ]));
    assert!(out.contains("scene triangles read"), "{out}");
    let (g, gt) = png(&grey);
    let (c, ct) = png(&rgb);
    assert_eq!((gt, ct), (image::ColorType::L8, image::ColorType::Rgb8));
    // The material of each pixel from the reference's visible surface (the same triangles,
    // fill rule and depth test), through the one shared look-up.
    let l = shadelsi_scene::load(&scene).unwrap();
    let r = render(
        &l,
        RefMethod::parse("kai-cubic").unwrap(),
        &shadelsi_spec::Spec::builtin(),
    );
    let ramps: Vec<_> = l.materials.iter().map(|m| m.ramp.clone()).collect();
    let want = colourise(
        &g,
        &r.material,
        &ramps,
        shadelsi_spec::Spec::builtin().output.full_scale(),
    );
    let both = r
        .material
        .iter()
        .collect::<std::collections::BTreeSet<_>>()
        .len();
    assert_eq!(both, 3, "both materials and the background are in view");
    let bad = (0..g.len())
        .filter(|&k| c[3 * k..3 * k + 3] != want[3 * k..3 * k + 3])
        .count();
    assert_eq!(bad, 0, "{bad} pixels differ from the reference look-up");
    // And reference --rgb of the same method is the same look-up of its own pixels.
    let refp = d.path().join("ref.png");
    ok(&shadelsi(&[
        "reference",
        "--scene",
        s,
        "--method",
        "kai-cubic",
        "--rgb",
        "--out",
        refp.to_str().unwrap(),
    ]));
    assert_eq!(png(&refp).0, r.rgb());
}

#[test]
fn reference_defaults_to_exact_phong_and_says_so() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("r.png");
    let o = ok(&shadelsi(&[
        "reference",
        "--scene",
        "torus",
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(o.contains("reference phong in f64"), "{o}");
    assert!(
        o.contains("triangles read 192, drawn 96; culled 96 back-facing"),
        "{o}"
    );
    let help = String::from_utf8_lossy(&shadelsi(&["reference", "--help"]).stdout).into_owned();
    assert!(help.contains("phong (exact Phong shading)"), "{help}");
    assert!(help.contains("[default: phong]"), "{help}");
}

#[test]
fn scenes_bounds_prints_the_bounds_and_the_fit() {
    let d = tempfile::tempdir().unwrap();
    let scene = d.path().join("two.json");
    std::fs::write(&scene, TWO_RAMPS).unwrap();
    let o = shadelsi(&["scenes", "--bounds", scene.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(v["meshes"].as_array().unwrap().len(), 2);
    // The uv sphere's poles are at y = +-1, the icosphere reaches x = 0.6 + 0.8.
    assert!(
        (v["all"]["max"][0].as_f64().unwrap() - 1.4).abs() < 1e-9,
        "{v}"
    );
    assert!(
        (v["all"]["min"][1].as_f64().unwrap() + 1.0).abs() < 1e-9,
        "{v}"
    );
    assert!(v["fit"]["near"].as_f64().unwrap() > 0.0, "{v}");
    let text = ok(&shadelsi(&["scenes", "--bounds", scene.to_str().unwrap()]));
    assert!(text.contains("fit camera: \"perspective\""), "{text}");
}

#[test]
fn an_obj_with_normals_on_some_faces_says_it_recomputed_them() {
    let d = tempfile::tempdir().unwrap();
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 2 4 3\n";
    std::fs::write(d.path().join("half.obj"), obj).unwrap();
    let scene = d.path().join("s.json");
    std::fs::write(
        &scene,
        r#"{ "width": 64, "height": 48, "camera": { "fit": {} },
  "light": { "direction": [0, 0, 1] }, "meshes": [ { "obj": { "path": "half.obj" } } ] }"#,
    )
    .unwrap();
    let out = d.path().join("o.png");
    let o = ok(&shadelsi(&[
        "reference",
        "--scene",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(
        o.contains("`half.obj`: model `unnamed_object` has normals on only some faces")
            && o.contains("recomputed smooth normals"),
        "{o}"
    );
}
