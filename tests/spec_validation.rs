//! Validation that follows the promises (issue 18): a spec or a material the chip cannot keep
//! the documented bound for is refused with its field named, and every spec edit that
//! validates renders a built-in scene within the error budget against its f64 reference.

use proptest::prelude::*;
use serde_json::{json, Value};
use shadelsi_lab::compare::{compare, Against};
use shadelsi_scene::{Limits, ScreenScene};
use shadelsi_setup::{setup, Method, SetupError, SetupOptions};
use shadelsi_spec::{Spec, BUILTIN_JSON, METHODS};
use std::path::Path;

/// The built-in spec as JSON, edited, then parsed and validated as a file would be.
fn parse_edited(edit: impl FnOnce(&mut Value)) -> Result<Spec, String> {
    let mut v: Value = serde_json::from_str(BUILTIN_JSON).unwrap();
    edit(&mut v);
    Spec::parse(&v.to_string(), "bad.json").map_err(|e| e.to_string())
}

/// A spec edit (on the JSON).
type JsonEdit = Box<dyn FnOnce(&mut Value)>;

/// The index of the mode called `name` in the built-in table.
fn mode(name: &str) -> usize {
    Spec::builtin()
        .modes
        .iter()
        .position(|m| m.name == name)
        .unwrap()
}

/// Each spec of the fuzz campaign that validated on main and drew a wrong image (the figure is
/// main's largest error, `shadelsi compare`), and the error it gets now.
#[test]
fn specs_that_validated_but_could_not_work_are_refused_with_the_field() {
    let cubic2 = mode("cubic2");
    let quad2 = mode("quad2");
    let cases: Vec<(&str, JsonEdit, String)> = vec![
        (
            "cubic2 span_regs [] (235 LSB)",
            Box::new(move |v| v["modes"][cubic2]["span_regs"] = json!([])),
            format!("bad.json: field `modes[{cubic2}].span_regs`: register d.f is read by the adders but never loaded: expected it in span_regs"),
        ),
        (
            "cubic2 phases [[]] (76 LSB)",
            Box::new(move |v| v["modes"][cubic2]["phases"] = json!([[]])),
            format!("bad.json: field `modes[{cubic2}].phases`: no adder steps d.f (expected [\"d.f\", \"d.d1\"]): a channel of degree 3 steps f and each difference below the top one every pixel"),
        ),
        (
            "quad2 tri_regs [] (62 LSB)",
            Box::new(move |v| v["modes"][quad2]["tri_regs"] = json!([])),
            format!("bad.json: field `modes[{quad2}].tri_regs`: register d.d2 is read by the adders but never loaded: expected it in tri_regs (or span_regs)"),
        ),
        (
            "channels.d.frac 47 (165 LSB)",
            Box::new(|v| v["channels"]["d"]["frac"] = json!(47)),
            "bad.json: field `channels.d.frac`: channel d holds intensities up to twice the full scale (the diffuse tap's range, 2^(output.pixel_bits + 1) = 512 LSB): it needs at least 9 integer bits, got 0 (s0.47)".into(),
        ),
        (
            "unsigned d with a load of 0 bits (165 LSB)",
            Box::new(|v| {
                v["channels"]["d"] = json!({"width": 48, "frac": 48, "signed": false});
                v["loads"]["d"] = json!([0, 0, 48, 48]);
            }),
            "bad.json: field `loads.d[0]`: expected a load width from 1 (every integer bit and the sign, and at least 1) to the register width 48, got 0".into(),
        ),
        (
            "tri_regs listing one register 10,001 times (24 GB in verilator)",
            Box::new(move |v| {
                let mut regs = vec![json!("d.d2"); 10_001];
                regs.push(json!("s.d2"));
                v["modes"][quad2]["tri_regs"] = Value::Array(regs);
            }),
            format!("bad.json: field `modes[{quad2}].tri_regs[1]`: register d.d2 is loaded twice (each register is loaded once, by TRI or by SPAN)"),
        ),
        (
            "the diffuse tap as wide as channel d",
            Box::new(|v| {
                v["channels"]["d"] = json!({"width": 13, "frac": 4, "signed": false});
                v["loads"]["d"] = json!([13, 13, 13, 13]);
            }),
            "bad.json: field `channels.d.width`: the diffuse tap (output.pixel_bits + 1 + output.frac = 13 bits) must be narrower than channel d, which has 13 bits".into(),
        ),
    ];
    for (what, edit, want) in cases {
        match parse_edited(edit) {
            Ok(_) => panic!("{what}: validated"),
            Err(e) => assert_eq!(e, want, "{what}"),
        }
    }
}

/// The mode contract's other rules, each by the field it names.
#[test]
fn the_mode_contract_names_its_field() {
    let cubic2 = mode("cubic2");
    let linear = mode("linear");
    let refused = |edit: JsonEdit, field: &str, says: &str| {
        let e = parse_edited(edit).expect_err(field);
        assert!(
            e.starts_with(&format!("bad.json: field `{field}`: ")) && e.contains(says),
            "{e}"
        );
    };
    // d.d1 steps in phase 0 from a d.d2 that phase 0 also changes, but f reads d.d1 in
    // phase 1: f would add the next pixel's difference.
    refused(
        Box::new(move |v| {
            v["modes"][cubic2]["phases"] = json!([
                [["d.d1", "d.d2"], ["d.d2", "d.d3"], ["s.f", "s.d1"]],
                [["d.f", "d.d1"], ["s.d1", "s.d2"], ["s.d2", "s.d3"]]
            ])
        }),
        &format!("modes[{cubic2}].phases[1]"),
        "d.f is stepped in phase 1, after d.d1 changes in phase 0",
    );
    refused(
        Box::new(move |v| {
            v["modes"][cubic2]["phases"][1]
                .as_array_mut()
                .unwrap()
                .push(json!(["d.f", "d.d1"]))
        }),
        &format!("modes[{cubic2}].phases[1][3]"),
        "d.f is stepped in phases 0 and 1",
    );
    refused(
        Box::new(move |v| {
            v["modes"][linear]["phases"][0] = json!([["d.f", "d.d1"], ["d.d1", "d.d2"]])
        }),
        &format!("modes[{linear}].phases[0][1]"),
        "steps d.d1, outside the mode's channels (d) and degree 1",
    );
    refused(
        Box::new(move |v| {
            v["modes"][cubic2]["span_regs"] =
                json!(["d.f", "d.d1", "d.d2", "s.f", "s.d1", "s.d2", "d.f"])
        }),
        &format!("modes[{cubic2}].span_regs[6]"),
        "register d.f is loaded twice",
    );
    refused(
        Box::new(move |v| {
            v["modes"][cubic2]["tri_regs"] = json!(["d.d3", "s.d3", "d.d2"]);
            v["modes"][cubic2]["span_regs"] = json!(["d.f", "d.d1", "s.f", "s.d1", "s.d2"]);
        }),
        &format!("modes[{cubic2}].tri_regs[2]"),
        "register d.d2 changes from one scanline to the next",
    );
    refused(
        Box::new(move |v| v["modes"][linear]["span_regs"] = json!(["d.f", "s.f"])),
        &format!("modes[{linear}].span_regs[1]"),
        "register s.f is outside the mode's channels (d) and degree 1: nothing reads it",
    );
    refused(
        Box::new(move |v| v["modes"][linear]["channels"] = json!(["d", "d"])),
        &format!("modes[{linear}].channels"),
        "channel `d` is listed twice",
    );
    refused(
        Box::new(move |v| v["modes"][linear]["methods"] = json!(["gouraud", "phong"])),
        &format!("modes[{linear}].methods[1]"),
        "unknown method `phong`",
    );
    refused(
        Box::new(move |v| v["modes"][linear]["methods"] = json!(["kai-cubic"])),
        &format!("modes[{linear}].methods[0]"),
        "method kai-cubic needs degree 3, the mode has 1",
    );
    refused(
        Box::new(move |v| v["modes"][linear]["name"] = json!("cubic2")),
        &format!("modes[{cubic2}].name"),
        "mode name `cubic2` is already used",
    );
    refused(
        Box::new(|v| {
            v["channels"]["s"] = json!({"width": 55, "frac": 54, "signed": true});
            v["loads"]["s"] = json!([32, 32, 55, 55]);
        }),
        "channels.s.frac",
        "channel s holds N.H up to 1.0",
    );
    // A schedule that keeps the contract in another shape validates: the top difference
    // loaded per span, the span registers in another word order, the two-clock cubic2 in
    // one clock with six adders.
    parse_edited(move |v| {
        v["modes"][cubic2]["tri_regs"] = json!([]);
        v["modes"][cubic2]["span_regs"] =
            json!(["s.d3", "d.d2", "d.f", "d.d1", "s.f", "s.d1", "s.d2", "d.d3"]);
        v["timing"]["adders"] = json!(6);
        let all: Vec<Value> = v["modes"][cubic2]["phases"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|p| p.as_array().unwrap().clone())
            .collect();
        v["modes"][cubic2]["phases"] = json!([all]);
    })
    .unwrap();
}

/// The spec's method table is the setup's. kai-adaptive is not in it: no mode lists it, since
/// it picks among all the spec's modes per triangle (and loads tables as kai-cubic does).
#[test]
fn the_spec_knows_the_setups_methods() {
    let listed: Vec<Method> = Method::ALL
        .into_iter()
        .filter(|m| !matches!(m, Method::KaiAdaptive(_)))
        .collect();
    assert_eq!(METHODS.len(), listed.len());
    for (need, m) in METHODS.iter().zip(listed) {
        assert_eq!(need.name, m.name());
        assert_eq!(need.degree, m.degree(), "{m}");
        assert_eq!(need.specular, m != Method::Gouraud, "{m}");
    }
}

/// Without cubic2, kai-cubic fell back to cubic1 and dropped the highlight (101 LSB); now the
/// setup refuses a glossy material with the reason, and still draws a matte one.
#[test]
fn a_method_without_a_power_table_mode_refuses_a_glossy_material() {
    let spec = parse_edited(|v| {
        let modes = v["modes"].as_array_mut().unwrap();
        modes.retain(|m| m["name"] != "cubic2");
    })
    .expect("a diffuse-only cubic is a valid chip");
    let glossy = shadelsi_scene::builtin("default").unwrap();
    let e = setup(&spec, &glossy, Method::KaiCubic, SetupOptions::default()).unwrap_err();
    assert_eq!(
        e,
        SetupError::NoPowerTable {
            method: Method::KaiCubic,
            material: 0
        }
    );
    assert!(
        e.to_string().contains(
            "no mode of the hw-spec with the power table (specular_table) lists method kai-cubic"
        ),
        "{e}"
    );
    let matte = shadelsi_scene::builtin("matte").unwrap();
    let c = compare(&spec, &matte, Method::KaiCubic, Against::Same).unwrap();
    assert!(c.pass(), "{:?}", c.failure());
    // Gouraud carries the specular term in channel d and needs no table.
    let c = compare(&spec, &glossy, Method::Gouraud, Against::Same).unwrap();
    assert!(c.pass(), "{:?}", c.failure());
}

/// A scene with the default scene's material edited.
fn scene_with(material: Value, limits: &Limits) -> Result<ScreenScene, String> {
    let mut v: Value =
        serde_json::from_str(shadelsi_scene::builtin_json("default").unwrap()).unwrap();
    v["material"] = material;
    shadelsi_scene::parse_for(&v.to_string(), "m.json", Path::new("."), limits)
        .map_err(|e| e.to_string())
}

#[test]
fn a_material_channel_d_cannot_hold_is_refused_with_its_field_and_range() {
    let limits = Limits::builtin();
    let max = shadelsi_scene::material_fit::max_diffuse(&limits);
    // s11.36 holds up to 2^11 - 2^-36 output LSB: 8.03 x the full scale 255.
    assert!(
        (max - (2048.0 - 2f64.powi(-36)) / 255.0).abs() < 1e-12,
        "{max}"
    );
    let e = scene_with(
        json!({"ambient": 0.1, "diffuse": 9, "specular": 0.5, "shininess": 20}),
        &limits,
    )
    .unwrap_err();
    assert_eq!(e, "m.json: field `material.diffuse`: diffuse must be 0 to 8.0314, got 9: channel d (s11.36, below 2^11 output LSB) holds 255 x diffuse at N.L = 1");
    let e = scene_with(
        json!({"ambient": 0.1, "diffuse": 7, "specular": 1.5, "shininess": 20}),
        &limits,
    )
    .unwrap_err();
    assert!(
        e.starts_with(
            "m.json: field `material.specular`: diffuse + specular must be 0 to 8.0314, got 8.5"
        ),
        "{e}"
    );
    // Named materials by their name; the check follows the spec in use.
    let mut v: Value =
        serde_json::from_str(shadelsi_scene::builtin_json("two-materials").unwrap()).unwrap();
    v["materials"]["gloss"]["diffuse"] = json!(3);
    let text = v.to_string();
    shadelsi_scene::parse_for(&text, "m.json", Path::new("."), &limits).expect("3 fits s11.36");
    let narrow = parse_edited(|v| {
        v["channels"]["d"] = json!({"width": 46, "frac": 36, "signed": true});
        v["loads"]["d"] = json!([32, 32, 46, 46]);
    })
    .unwrap();
    let e = shadelsi_scene::parse_for(&text, "m.json", Path::new("."), &Limits::from_spec(&narrow))
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("m.json: field `materials.gloss.diffuse`: diffuse must be 0 to 2.0078, got 3: channel d (s9.36"), "{e}");
}

/// Up to the limit a material draws within 1 LSB of its method in f64 with every method: the
/// largest diffuse, a large specular (the power table's entries clamp where the pixel
/// saturates), a large ambient (the same for the ambient register). On main a diffuse of
/// 1e20 drew the highlight 235 LSB dark; it is refused now.
#[test]
fn materials_up_to_the_limit_draw_within_1_lsb() {
    let limits = Limits::builtin();
    let spec = Spec::builtin();
    let max = shadelsi_scene::material_fit::max_diffuse(&limits);
    for m in [
        json!({"ambient": 0.05, "diffuse": max, "specular": 0.0, "shininess": 20}),
        json!({"ambient": 0.05, "diffuse": 0.5, "specular": max - 0.5, "shininess": 20}),
        json!({"ambient": 9.0, "diffuse": 0.5, "specular": 0.5, "shininess": 20}),
    ] {
        let scene = scene_with(m.clone(), &limits).unwrap();
        for method in Method::ALL {
            let c = compare(&spec, &scene, method, Against::Same).unwrap();
            assert!(c.pass(), "{m} {method}: {:?}", c.failure());
        }
    }
    assert!(scene_with(
        json!({"ambient": 0.05, "diffuse": 1e20, "specular": 0.5, "shininess": 20}),
        &limits
    )
    .is_err());
}

/// One random edit of the built-in spec: a field and a value, some of which keep the
/// contract (another word order, the top difference per span, another phase for an adder
/// whose addend steps no earlier) and some of which break it.
#[derive(Debug, Clone)]
enum Edit {
    /// Remove register `k` (mod len) from a mode's span_regs (false) or tri_regs (true).
    DropReg(usize, bool, usize),
    /// Move the last tri register of a mode to its span registers.
    TopPerSpan(usize),
    /// Move a span register of a mode to its tri registers.
    SpanToTri(usize, usize),
    /// Rotate a mode's span registers by k.
    Rotate(usize, usize),
    /// Move adder k (of the concatenated phases) of a mode to phase p (a new one if 1).
    MoveAdder(usize, usize, usize),
    /// Remove adder k of a mode.
    DropAdder(usize, usize),
    /// Set a number field (JSON path) to a value.
    Number(&'static [&'static str], u64),
    /// Channel d unsigned.
    Unsigned,
}

fn edit_strategy() -> impl Strategy<Value = Edit> {
    let n = Spec::builtin().modes.len();
    let number: &[(&[&str], std::ops::RangeInclusive<u64>)] = &[
        (&["channels", "d", "frac"], 20..=47),
        (&["channels", "d", "width"], 12..=64),
        (&["channels", "s", "frac"], 16..=56),
        (&["loads", "d", "0"], 0..=48),
        (&["loads", "d", "1"], 0..=48),
        (&["loads", "s", "0"], 0..=56),
        (&["output", "pixel_bits"], 1..=8),
        (&["output", "frac"], 0..=8),
        (&["output", "table_addr_bits"], 2..=12),
        (&["output", "table_interp_bits"], 0..=8),
        (&["frame", "max_span"], 1..=4095),
        (&["frame", "coord_bits"], 7..=13),
        (&["timing", "adders"], 1..=8),
        (&["bus", "width"], 28..=64),
    ];
    let numbers: Vec<BoxedStrategy<Edit>> = number
        .iter()
        .map(|(p, r)| {
            let p: &'static [&'static str] = p;
            r.clone().prop_map(move |v| Edit::Number(p, v)).boxed()
        })
        .collect();
    prop_oneof![
        (0..n, any::<bool>(), 0usize..8).prop_map(|(m, t, k)| Edit::DropReg(m, t, k)),
        (0..n).prop_map(Edit::TopPerSpan),
        (0..n, 0usize..8).prop_map(|(m, k)| Edit::SpanToTri(m, k)),
        (0..n, 1usize..8).prop_map(|(m, k)| Edit::Rotate(m, k)),
        (0..n, 0usize..8, 0usize..2).prop_map(|(m, k, p)| Edit::MoveAdder(m, k, p)),
        (0..n, 0usize..8).prop_map(|(m, k)| Edit::DropAdder(m, k)),
        proptest::strategy::Union::new(numbers),
        Just(Edit::Unsigned),
    ]
}

fn apply(v: &mut Value, e: &Edit) {
    let list = |v: &mut Value, m: usize, name: &str| -> Vec<Value> {
        v["modes"][m][name].as_array().unwrap().clone()
    };
    match *e {
        Edit::DropReg(m, tri, k) => {
            let name = if tri { "tri_regs" } else { "span_regs" };
            let mut l = list(v, m, name);
            if !l.is_empty() {
                l.remove(k % l.len());
            }
            v["modes"][m][name] = Value::Array(l);
        }
        Edit::TopPerSpan(m) => {
            let mut t = list(v, m, "tri_regs");
            if let Some(r) = t.pop() {
                let mut s = list(v, m, "span_regs");
                s.push(r);
                v["modes"][m]["span_regs"] = Value::Array(s);
            }
            v["modes"][m]["tri_regs"] = Value::Array(t);
        }
        Edit::SpanToTri(m, k) => {
            let mut s = list(v, m, "span_regs");
            if s.is_empty() {
                return;
            }
            let r = s.remove(k % s.len());
            let mut t = list(v, m, "tri_regs");
            t.push(r);
            v["modes"][m]["span_regs"] = Value::Array(s);
            v["modes"][m]["tri_regs"] = Value::Array(t);
        }
        Edit::Rotate(m, k) => {
            let mut s = list(v, m, "span_regs");
            if s.is_empty() {
                return;
            }
            let k = k % s.len();
            s.rotate_left(k);
            v["modes"][m]["span_regs"] = Value::Array(s);
        }
        Edit::MoveAdder(m, k, p) => {
            let mut phases: Vec<Vec<Value>> = list(v, m, "phases")
                .into_iter()
                .map(|p| p.as_array().unwrap().clone())
                .collect();
            let total: usize = phases.iter().map(Vec::len).sum();
            if total == 0 {
                return;
            }
            let mut k = k % total;
            let from = phases
                .iter()
                .position(|p| {
                    if k < p.len() {
                        true
                    } else {
                        k -= p.len();
                        false
                    }
                })
                .unwrap();
            let a = phases[from].remove(k);
            if p >= phases.len() {
                phases.push(vec![]);
            }
            let to = p.min(phases.len() - 1);
            phases[to].push(a);
            v["modes"][m]["phases"] = json!(phases);
        }
        Edit::DropAdder(m, k) => {
            let mut phases: Vec<Vec<Value>> = list(v, m, "phases")
                .into_iter()
                .map(|p| p.as_array().unwrap().clone())
                .collect();
            let p = k % phases.len();
            if !phases[p].is_empty() {
                let i = k % phases[p].len();
                phases[p].remove(i);
            }
            v["modes"][m]["phases"] = json!(phases);
        }
        Edit::Number(path, x) => {
            let mut at = &mut *v;
            for key in path {
                at = match key.parse::<usize>() {
                    Ok(i) => &mut at[i],
                    Err(_) => &mut at[*key],
                };
            }
            *at = json!(x);
        }
        Edit::Unsigned => v["channels"]["d"]["signed"] = json!(false),
    }
}

/// Edits the fuzz campaign would make: when the edited spec validates, every method the setup
/// takes draws the triangle scene and the two-materials scene within the error budget of the
/// edited spec against the method in f64, with identical coverage.
fn validates_then_renders_within_the_bound(edits: &[Edit]) -> Result<bool, TestCaseError> {
    let Ok(spec) = parse_edited(|v| edits.iter().for_each(|e| apply(v, e))) else {
        return Ok(false);
    };
    for name in ["triangle", "two-materials"] {
        let Ok(scene) = shadelsi_scene::resolve_for(name, &Limits::from_spec(&spec)) else {
            continue;
        };
        // The budget of the scene's glossiest material, plus the output rounding.
        let bound = scene
            .materials
            .iter()
            .map(|m| spec.error_bound(m.specular, m.shininess).total())
            .fold(0.0, f64::max);
        let allowed = (bound + 1.0).floor().max(1.0) as u32;
        for method in Method::ALL {
            if setup(&spec, &scene, method, SetupOptions::default()).is_err() {
                continue;
            }
            let c = compare(&spec, &scene, method, Against::Same).unwrap();
            prop_assert!(
                c.chip_ok(),
                "{edits:?} {name} {method}: the chip raised {}",
                c.model.status.describe()
            );
            prop_assert_eq!(
                c.diff.coverage_mismatch,
                0,
                "{:?} {} {}",
                edits,
                name,
                method
            );
            prop_assert!(
                c.diff.max_abs <= allowed,
                "{edits:?} {name} {method}: {} LSB, budget {bound:.3} (allowed {allowed})",
                c.diff.max_abs
            );
        }
    }
    Ok(true)
}

proptest! {
    // Bounded: 128 cases on two small scenes (a few seconds in release).
    #![proptest_config(ProptestConfig::with_cases(128))]
    #[test]
    fn a_spec_edit_that_validates_renders_within_its_bound(
        edits in proptest::collection::vec(edit_strategy(), 1..3)
    ) {
        validates_then_renders_within_the_bound(&edits)?;
    }
}

/// The property's edits are not all refused: of a fixed sample some validate, some not.
#[test]
fn the_edits_reach_both_sides_of_validation() {
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let strategy = proptest::collection::vec(edit_strategy(), 1..3);
    let (mut valid, mut refused) = (0, 0);
    for _ in 0..200 {
        let edits = strategy.new_tree(&mut runner).unwrap().current();
        match parse_edited(|v| edits.iter().for_each(|e| apply(v, e))) {
            Ok(_) => valid += 1,
            Err(_) => refused += 1,
        }
    }
    assert!(
        valid > 40 && refused > 40,
        "valid {valid} refused {refused}"
    );
}
