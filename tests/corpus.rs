//! The corpus of real meshes (`tests/corpus/`: teapot, spot, fandisk, Stanford bunny; credits
//! in its README), framed at 640x480:
//!
//! * the committed scene files are what `shadelsi_suite::corpus` computes from the OBJ files
//!   (rewritten only with `SHADELSI_BLESS=1`);
//! * every scene with every method: the chip against its own method in f64, within 1 LSB and
//!   with identical coverage (what `shadelsi compare --against same` checks);
//! * golden images: the model's frame buffer for every method (bit-exact,
//!   `tests/golden/corpus-model/`) and the exact-Phong reference (1 LSB float tolerance,
//!   `tests/golden/corpus-reference/`), the mechanism of tests/golden_images.rs. Bless with
//!   `SHADELSI_BLESS=1 cargo test --release --test corpus`.

use rayon::prelude::*;
use shadelsi_reference::RefMethod;
use shadelsi_scene::ScreenScene;
use shadelsi_setup::Method;
use shadelsi_spec::Spec;
use shadelsi_suite::corpus::{scene_json, scene_path, BENCH_SIZE, MESHES, TEST_SIZE};
use shadelsi_suite::golden::{run_all, Rendered, Tolerance};

fn blessing() -> bool {
    std::env::var("SHADELSI_BLESS").is_ok_and(|v| v == "1")
}

fn load(name: &str) -> ScreenScene {
    let p = scene_path(name, TEST_SIZE);
    shadelsi_scene::load(&p).unwrap_or_else(|e| panic!("{e}"))
}

/// Equal JSON, numbers within 1e-12 relative (serde_json's float parsing is not always
/// the exact inverse of its printing).
fn same_json(a: &serde_json::Value, b: &serde_json::Value) -> bool {
    use serde_json::Value as V;
    match (a, b) {
        (V::Number(x), V::Number(y)) => {
            let (x, y) = (
                x.as_f64().unwrap_or(f64::NAN),
                y.as_f64().unwrap_or(f64::NAN),
            );
            (x - y).abs() <= 1e-12 * x.abs().max(y.abs()).max(1.0)
        }
        (V::Array(x), V::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(a, b)| same_json(a, b))
        }
        (V::Object(x), V::Object(y)) => {
            x.len() == y.len()
                && x.iter()
                    .all(|(k, v)| y.get(k).is_some_and(|w| same_json(v, w)))
        }
        _ => a == b,
    }
}

#[test]
fn scene_files_frame_their_meshes() {
    let mut stale = Vec::new();
    for (name, obj) in MESHES {
        let text = std::fs::read_to_string(shadelsi_suite::corpus::dir().join(obj))
            .unwrap_or_else(|e| panic!("cannot read tests/corpus/{obj}: {e}"));
        for size in [TEST_SIZE, BENCH_SIZE] {
            let want = scene_json(name, obj, &text, size).unwrap_or_else(|e| panic!("{e}"));
            let path = scene_path(name, size);
            if blessing() {
                let body = serde_json::to_string_pretty(&want).expect("json") + "\n";
                std::fs::write(&path, body)
                    .unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
                continue;
            }
            let have: Option<serde_json::Value> = std::fs::read_to_string(&path)
                .ok()
                .and_then(|t| serde_json::from_str(&t).ok());
            if !have.as_ref().is_some_and(|h| same_json(h, &want)) {
                stale.push(path.display().to_string());
            }
        }
    }
    assert!(
        stale.is_empty(),
        "corpus scene files missing or not what shadelsi_suite::corpus computes: {stale:?}; \
         run `SHADELSI_BLESS=1 cargo test --release --test corpus`"
    );
}

#[test]
fn chip_is_within_1lsb_of_its_method_with_identical_coverage() {
    let spec = Spec::builtin();
    let cases: Vec<(&str, Method)> = MESHES
        .iter()
        .flat_map(|&(n, _)| Method::ALL.into_iter().map(move |m| (n, m)))
        .collect();
    let failures: Vec<String> = cases
        .par_iter()
        .filter_map(|&(name, method)| {
            let sc = load(name);
            let (d, r, _) = shadelsi_suite::compare(&spec, &sc, method, RefMethod::Same(method));
            let ok = d.within_1lsb() && r.status.errors == 0 && !r.truncated && d.compared > 0;
            (!ok).then(|| {
                format!(
                    "{name}-{}: max {} LSB over {} pixels ({} over 1 LSB), coverage mismatches \
                     {}, first {:?}, chip {}",
                    method.name(),
                    d.max_abs,
                    d.compared,
                    d.over_1lsb,
                    d.coverage_mismatch,
                    d.first_mismatch,
                    r.status.describe()
                )
            })
        })
        .collect();
    assert!(
        failures.is_empty(),
        "{} of {} corpus cases break the 1 LSB / coverage promise:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

#[test]
fn corpus_images_match_goldens() {
    let spec = Spec::builtin();
    let mut cases: Vec<(&str, Option<Method>)> = MESHES
        .iter()
        .flat_map(|&(n, _)| Method::ALL.into_iter().map(move |m| (n, Some(m))))
        .collect();
    cases.extend(MESHES.iter().map(|&(n, _)| (n, None)));
    let rendered: Vec<Rendered> = cases
        .par_iter()
        .map(|&(name, method)| {
            let sc = load(name);
            let (kind, label, pixels, tolerance) = match method {
                Some(m) => {
                    let (_, _, fb) = shadelsi_suite::simulate(&spec, &sc, m);
                    ("corpus-model", m.name(), fb, Tolerance::Exact)
                }
                None => {
                    let img = shadelsi_reference::render(&sc, RefMethod::Phong, &spec);
                    ("corpus-reference", "phong", img.pixels, Tolerance::Float)
                }
            };
            Rendered {
                kind,
                name: format!("{name}-{label}"),
                width: sc.width,
                height: sc.height,
                pixels,
                tolerance,
            }
        })
        .collect();
    let (model, reference): (Vec<Rendered>, Vec<Rendered>) =
        rendered.into_iter().partition(|r| r.kind == "corpus-model");
    run_all("corpus-model", model);
    run_all("corpus-reference", reference);
}
