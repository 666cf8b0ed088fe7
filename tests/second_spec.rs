//! The second spec, hw-spec/shadelsi-2.json (a 64-bit bus with dense packing, a deeper span
//! queue): it loads, and on a corpus scene (the Stanford bunny at 640x480, small triangles)
//! the chip built to it stays within 1 LSB of each method in f64 with identical coverage,
//! while its command stream is shorter than the paper's spec's. Its co-simulation is in
//! tests/cosim.rs (`the_second_spec_generates_rtl_that_matches_its_model`).

use shadelsi_reference::RefMethod;
use shadelsi_setup::{setup, Method, SetupOptions};
use shadelsi_spec::{Packing, Spec};
use shadelsi_suite::corpus::{scene_path, TEST_SIZE};

fn second_spec() -> Spec {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("hw-spec/shadelsi-2.json");
    Spec::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_second_spec_loads_with_dense_packing() {
    let spec = second_spec();
    assert_eq!(spec.name, "shadelsi-2");
    assert_eq!(spec.bus.packing, Packing::Dense);
    // The paper's spec keeps word packing, and does not write the field.
    let paper = Spec::builtin();
    assert_eq!(paper.bus.packing, Packing::Word);
    let json = serde_json::to_string(&paper).unwrap();
    assert!(!json.contains("packing"), "{json}");
}

#[test]
fn the_second_spec_renders_the_bunny_within_1lsb_in_fewer_words() {
    let spec = second_spec();
    let paper = Spec::builtin();
    let sc =
        shadelsi_scene::load(&scene_path("bunny", TEST_SIZE)).unwrap_or_else(|e| panic!("{e}"));
    for method in [Method::Gouraud, Method::KaiQuad, Method::KaiCubic] {
        let (d, r, _) = shadelsi_suite::compare(&spec, &sc, method, RefMethod::Same(method));
        assert!(
            d.within_1lsb() && r.status.errors == 0 && !r.truncated && d.compared > 0,
            "{method}: max {} LSB over {} pixels, coverage mismatches {}, chip {}",
            d.max_abs,
            d.compared,
            d.coverage_mismatch,
            r.status.describe()
        );
        let words = |s: &Spec| {
            setup(s, &sc, method, SetupOptions::default())
                .unwrap()
                .words
                .len()
        };
        let (dense, word) = (words(&spec), words(&paper));
        // Measured: 0.546 (gouraud), 0.503 (kai-quad), 0.466 (kai-cubic) of the paper's words.
        assert!(
            10 * dense <= 7 * word,
            "{method}: {dense} words on shadelsi-2, {word} on the paper's spec"
        );
    }
}
