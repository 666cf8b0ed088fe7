//! kai-adaptive (docs/method.md section 9) on the model, on a corpus scene and a built-in one:
//!
//! * its frame buffer stays within the stated bound of kai-cubic's: no pixel more than
//!   `bound.max` LSB away, the sum of the differences at most `bound.mean` LSB per pixel drawn
//!   (the per-triangle mean bound summed over the triangles), identical coverage;
//! * with a zero bound the frame buffer is kai-cubic's, bit for bit (so the setup's own pixel
//!   rule is the chip's);
//! * it keeps the 1-LSB promise against its own f64 reference;
//! * at every crossing of a shared edge its value jump (`machband`) is at most kai-cubic's plus
//!   twice the edge bound;
//! * the setup's per-mode triangle counts are those of the triangles it sends, and it uses
//!   more than one mode.

use shadelsi_lab::compare::{compare, Against};
use shadelsi_lab::model::{run_model, set_up, ModelImage};
use shadelsi_scene::ScreenScene;
use shadelsi_setup::adaptive::{Bound, DEFAULT_BOUND};
use shadelsi_setup::{setup, Method, SetupOptions};
use shadelsi_spec::Spec;
use shadelsi_suite::corpus::{scene_path, TEST_SIZE};

fn scenes() -> Vec<ScreenScene> {
    let corpus = shadelsi_scene::load(&scene_path("teapot", TEST_SIZE)).expect("teapot scene");
    let builtin = shadelsi_scene::resolve("torus").expect("built-in torus");
    vec![corpus, builtin]
}

fn run(spec: &Spec, s: &ScreenScene, m: Method) -> ModelImage {
    run_model(spec, s, m).unwrap_or_else(|e| panic!("{}: {m}: {e}", s.name))
}

/// (largest difference, sum of differences) over the pixels, after checking coverage.
fn difference(a: &ModelImage, b: &ModelImage, what: &str) -> (u8, u64) {
    assert_eq!(a.covered, b.covered, "{what}: coverage differs");
    assert_eq!(a.status.errors, 0, "{what}: the chip raised an error");
    let mut worst = 0;
    let mut sum = 0;
    for (p, q) in a.pixels.iter().zip(&b.pixels) {
        let d = p.abs_diff(*q);
        worst = worst.max(d);
        sum += u64::from(d);
    }
    (worst, sum)
}

#[test]
fn model_stays_within_the_bound_of_kai_cubic() {
    let spec = Spec::builtin();
    for s in scenes() {
        let cubic = run(&spec, &s, Method::KaiCubic);
        for bound in [DEFAULT_BOUND, Bound::new(2, 0.2, 2.0).expect("bound")] {
            let what = format!("{} kai-adaptive {bound}", s.name);
            let a = run(&spec, &s, Method::KaiAdaptive(bound));
            let (worst, sum) = difference(&a, &cubic, &what);
            assert!(
                worst <= bound.max,
                "{what}: a pixel {worst} LSB from kai-cubic"
            );
            let budget = bound.mean() * a.setup.pixels as f64;
            assert!(
                sum as f64 <= budget,
                "{what}: differences sum to {sum} LSB, over {budget} ({} pixels drawn)",
                a.setup.pixels
            );
            assert!(
                a.counters.clocks < cubic.counters.clocks,
                "{what}: {} clocks, kai-cubic {}",
                a.counters.clocks,
                cubic.counters.clocks
            );
        }
    }
}

#[test]
fn a_zero_bound_draws_kai_cubic_bit_for_bit() {
    let spec = Spec::builtin();
    let zero = Bound::new(0, 0.0, 0.0).expect("bound");
    for s in scenes() {
        let cubic = run(&spec, &s, Method::KaiCubic);
        let a = run(&spec, &s, Method::KaiAdaptive(zero));
        let what = format!("{} kai-adaptive {zero}", s.name);
        assert_eq!(difference(&a, &cubic, &what), (0, 0), "{what}");
        assert!(
            a.counters.clocks < cubic.counters.clocks,
            "{what}: no clock saved"
        );
    }
}

#[test]
fn chip_is_within_1lsb_of_its_own_f64_reference() {
    let spec = Spec::builtin();
    for s in scenes() {
        let c = compare(&spec, &s, Method::KaiAdaptive(DEFAULT_BOUND), Against::Same)
            .unwrap_or_else(|e| panic!("{}: {e}", s.name));
        assert!(c.pass(), "{}: {:?}", s.name, c.failure());
    }
}

#[test]
fn statistics_count_the_triangles_sent_per_mode() {
    let spec = Spec::builtin();
    let opts = SetupOptions {
        detail: true,
        skip_triangles: false,
    };
    for s in scenes() {
        let method = Method::KaiAdaptive(DEFAULT_BOUND);
        let st = setup(&spec, &s, method, opts).expect("setup");
        let mut want: Vec<(String, usize)> = Vec::new();
        for m in spec.modes() {
            let n = st
                .triangles
                .iter()
                .filter(|t| t.mode == m.name && !t.spans.is_empty())
                .count();
            if n > 0 {
                want.push((m.name.clone(), n));
            }
        }
        assert_eq!(st.stats.per_mode(&spec), want, "{}", s.name);
        assert!(want.len() > 1, "{}: one mode only: {want:?}", s.name);
        let cubic = set_up(&spec, &s, Method::KaiCubic).expect("setup");
        let sent = |v: Vec<(String, usize)>| v.iter().map(|(_, n)| n).sum::<usize>();
        assert_eq!(
            sent(st.stats.per_mode(&spec)),
            sent(cubic.stats.per_mode(&spec)),
            "{}: kai-adaptive sends other triangles than kai-cubic",
            s.name
        );
        assert!(st.stats.words < cubic.stats.words, "{}", s.name);
    }
}

#[test]
fn value_jumps_across_shared_edges_grow_by_at_most_twice_the_edge_bound() {
    use shadelsi_reference::{machband::crossings, RefMethod};
    for s in scenes() {
        let (_, cubic) = crossings(&s, RefMethod::Same(Method::KaiCubic));
        let (_, adaptive) = crossings(&s, RefMethod::Same(Method::KaiAdaptive(DEFAULT_BOUND)));
        assert_eq!(cubic.len(), adaptive.len(), "{}: other crossings", s.name);
        assert!(!cubic.is_empty(), "{}: no shared edge crossed", s.name);
        // The float evaluation of two polynomials at one point: 1e-9 LSB of slack.
        let allowed = 2.0 * DEFAULT_BOUND.edge() + 1e-9;
        for (c, a) in cubic.iter().zip(&adaptive) {
            assert!(
                a.value_jump <= c.value_jump + allowed,
                "{}: at ({}, {}) the jump is {} LSB, kai-cubic's {}",
                s.name,
                a.x,
                a.y,
                a.value_jump,
                c.value_jump
            );
        }
    }
}
