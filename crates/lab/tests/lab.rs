//! The experiments the CLI runs, called as the CLI calls them.

use shadelsi_lab::compare::{compare, Against};
use shadelsi_lab::model::run_model;
use shadelsi_lab::sweep::{sweep, SweepSpec, BROKEN};
use shadelsi_setup::Method;
use shadelsi_spec::edit::Group;
use shadelsi_spec::Spec;

/// The pixels the setup's spans cover are exactly those the reference covers, and the run
/// leaves no trace outside them (every nonzero frame- or z-buffer entry is inside).
#[test]
fn the_written_pixels_are_the_spans_and_match_the_reference() {
    let spec = Spec::builtin();
    for (name, _) in shadelsi_scene::builtin_list() {
        let scene = shadelsi_scene::builtin(name).unwrap();
        for method in Method::ALL {
            let c = compare(&spec, &scene, method, Against::Same).unwrap();
            assert!(c.pass(), "{name} {method}: {:?}", c.failure());
            assert_eq!(c.model.covered, c.reference.covered, "{name} {method}");
            let m = &c.model;
            for k in 0..m.pixels.len() {
                if m.pixels[k] != 0 || m.zbuf[k] != 0 {
                    assert!(
                        m.covered[k],
                        "{name} {method}: pixel {k} written outside the spans"
                    );
                }
            }
            let distinct = m.covered.iter().filter(|&&c| c).count() as u64;
            assert!(distinct <= m.counters.pixels_written, "{name} {method}");
        }
    }
}

#[test]
fn the_verdict_names_the_chip_error_the_coverage_and_the_bound() {
    let spec = Spec::builtin();
    let scene = shadelsi_scene::builtin("triangle").unwrap();
    let c = compare(&spec, &scene, Method::Gouraud, Against::Phong).unwrap();
    assert!(c.pass(), "{:?}", c.failure());
    assert!(
        c.diff.max_abs > 1,
        "exact Phong differs from Gouraud by more than 1 LSB"
    );
    // Against the same method the same error would fail.
    let mut same = c.clone();
    same.against = Against::Same;
    assert!(same.failure().unwrap().contains("exceeds the 1 LSB bound"));
    let mut cov = c.clone();
    cov.diff.coverage_mismatch = 3;
    assert!(cov
        .failure()
        .unwrap()
        .contains("3 pixels differ in coverage"));
    let mut chip = c.clone();
    chip.model.status.errors = 1;
    assert!(chip.failure().unwrap().starts_with("the chip raised"));
    let m = run_model(&spec, &scene, Method::Gouraud).unwrap();
    assert_eq!(m.status.errors, 0);
}

#[test]
fn the_sweep_finds_the_bound_and_reports_invalid_edits() {
    let base = Spec::builtin();
    let scenes = vec![shadelsi_scene::builtin("triangle").unwrap()];
    let shipped = base.channels.d.frac;
    let bits = [4, shipped, 200];
    let w = SweepSpec {
        base: &base,
        group: Group::D,
        bits: &bits,
        method: Method::KaiCubic,
        scenes: &scenes,
    };
    let rows = sweep(&w, &|| {}).unwrap();
    assert_eq!(rows.len(), 3);
    // 4 fraction bits cannot hold the method: the bound breaks already on the short spans.
    assert!(rows[0].invalid.is_none());
    assert!(rows[0].max_abs.unwrap() > 1, "{:?}", rows[0]);
    assert_eq!(rows[0].break_len, Some(16), "{:?}", rows[0].spans);
    // The shipped spec holds the bound on every span length.
    assert!(rows[1].max_abs.unwrap() <= 1, "{:?}", rows[1]);
    assert_eq!(rows[1].break_len, None, "{:?}", rows[1].spans);
    assert!(rows[1].spans.iter().all(|&(_, e)| e <= 1 && e != BROKEN));
    // 200 fraction bits do not fit the register: reported, not run.
    assert!(rows[2].invalid.is_some() && rows[2].scenes.is_empty());
}
