//! The fuzz harness's properties (`shadelsi_suite::fuzz`, the cargo-fuzz targets of `fuzz/`)
//! as a bounded proptest run on stable, well under a minute in release:
//!
//! * mutated scene text, mutated spec text, generated OBJ text and arbitrary command words
//!   never panic (and the fast path agrees with the stepped model on every stream);
//! * a generated scene within the documented ranges (docs/scene-format.md) that the parser
//!   accepts keeps the 1-LSB and coverage promise against the f64 reference of every method
//!   (what `shadelsi compare --against same` and tests/corpus.rs check), and so does a
//!   generated OBJ mesh framed by the fit camera.
//!
//! `cargo test --release --test fuzz_props -- --ignored write_fuzz_seeds` rewrites the seed
//! corpora of the cargo-fuzz targets (`fuzz/seeds/`) from the repository's files.

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use serde_json::{json, Value};
use shadelsi_setup::{setup, Method, SetupOptions};
use shadelsi_spec::{Spec, BUILTIN_JSON};
use shadelsi_suite::fuzz;

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/fixtures")
}

/// The scene texts mutations start from: the built-in scenes, and a corpus scene whose OBJ is
/// the fixture mesh.
fn scene_bases() -> Vec<String> {
    let mut v: Vec<String> = shadelsi_scene::builtin_list()
        .iter()
        .map(|(n, _)| {
            shadelsi_scene::builtin_json(n)
                .expect("built-in")
                .to_string()
        })
        .collect();
    v.push(corpus_scene_on_fixture());
    v
}

fn corpus_scene_on_fixture() -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus/spot-640x480.json");
    let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    text.replace("\"spot.obj\"", "\"mesh.obj\"")
}

/// Pieces of JSON a mutation inserts: structure, edge numbers, wrong types.
const TOKENS: &[&str] = &[
    "{",
    "}",
    "[",
    "]",
    ",",
    ":",
    "\"",
    "0",
    "-0",
    "1",
    "-1",
    "0.5",
    "9",
    "4096",
    "4095",
    "65536",
    "1e308",
    "1e999",
    "-1e200",
    "1e-320",
    "null",
    "true",
    "\"x\"",
    "[]",
    "{}",
    "[0, 0, 0]",
    "\"fit\": {}",
    "\"obj\": {\"path\": \"mesh.obj\"}",
    "\"two_sided\": true",
];

/// One edit of a text: at a position, delete up to a few characters, then insert a token or
/// repeat a slice of the text.
#[derive(Debug, Clone)]
struct Edit {
    at: usize,
    delete: usize,
    token: usize,
    copy: Option<(usize, usize)>,
}

fn edit() -> impl Strategy<Value = Edit> {
    (
        any::<usize>(),
        0usize..6,
        any::<usize>(),
        proptest::option::weighted(0.2, (any::<usize>(), 1usize..40)),
    )
        .prop_map(|(at, delete, token, copy)| Edit {
            at,
            delete,
            token,
            copy,
        })
}

/// `text` with the edits applied (ASCII bases: every byte position is a character boundary;
/// inserted tokens are ASCII too).
fn mutate(text: &str, edits: &[Edit]) -> String {
    let mut s = text.as_bytes().to_vec();
    for e in edits {
        let at = e.at % (s.len() + 1);
        let end = (at + e.delete).min(s.len());
        let insert: Vec<u8> = match e.copy {
            Some((from, len)) if !s.is_empty() => {
                let from = from % s.len();
                s[from..(from + len).min(s.len())].to_vec()
            }
            _ => TOKENS[e.token % TOKENS.len()].as_bytes().to_vec(),
        };
        s.splice(at..end, insert);
    }
    String::from_utf8(s).expect("ASCII edits of ASCII text")
}

fn vec3(lo: f64, hi: f64) -> impl Strategy<Value = Value> {
    [lo..hi, lo..hi, lo..hi].prop_map(|v| json!(v))
}

/// A material within the documented ranges where the chip keeps 1 LSB (docs/scene-format.md,
/// Materials): shininess 0 or 1..=256 with specular up to 1, and diffuse + specular within
/// what channel d holds (8.03 on the built-in spec; the loader refuses more, a test of its own
/// in tests/spec_validation.rs).
fn material() -> impl Strategy<Value = Value> {
    (
        0.0..3.0f64,
        0.0..7.0f64,
        prop_oneof![Just(0.0), 0.0..1.0f64],
        prop_oneof![Just(0.0), 1.0..=256.0f64],
    )
        .prop_map(|(a, d, s, m)| json!({"ambient": a, "diffuse": d, "specular": s, "shininess": m}))
}

fn transform() -> impl Strategy<Value = Value> {
    (0.5..1.5f64, vec3(-180.0, 180.0), vec3(-0.4, 0.4))
        .prop_map(|(s, r, t)| json!({"scale": s, "rotate_deg": r, "translate": t}))
}

/// A camera mesh of every procedural kind, small counts, with a transform and maybe two-sided.
fn camera_mesh() -> impl Strategy<Value = Value> {
    let kind = prop_oneof![
        (0u32..=2, 0.3..1.2f64)
            .prop_map(|(n, r)| json!({"icosphere": {"radius": r, "subdivisions": n}})),
        (3u32..=16, 2u32..=8).prop_map(|(s, r)| json!({"uv_sphere": {"segments": s, "rings": r}})),
        (3u32..=16, 3u32..=8, 0.1..0.4f64).prop_map(|(s, t, m)| {
            json!({"torus": {"segments": s, "sides": t, "minor_radius": m}})
        }),
        (3u32..=16, any::<bool>())
            .prop_map(|(s, c)| json!({"cylinder": {"segments": s, "caps": c}})),
        (1u32..=4, 1u32..=4).prop_map(|(x, y)| json!({"plane": {"divisions": [x, y]}})),
        Just(json!({"obj": {"path": "mesh.obj"}})),
    ];
    (kind, transform(), any::<bool>()).prop_map(|(mut k, t, two)| {
        k["transform"] = t;
        k["two_sided"] = json!(two);
        k
    })
}

fn camera() -> impl Strategy<Value = Value> {
    prop_oneof![
        Just(Value::Null),
        (vec3(-1.0, 1.0), 20.0..60.0f64).prop_map(|(d, f)| {
            json!({"fit": {"direction": [d[0], d[1], d[2].as_f64().unwrap() - 1.5], "fov_y_deg": f}})
        }),
        (vec3(-2.0, 2.0), 1.5..4.0f64).prop_map(|(e, h)| {
            json!({"orthographic": {"eye": [e[0], e[1], 4.0], "height": h, "near": 1.0, "far": 8.0}})
        }),
        (vec3(-1.0, 1.0), 0.5..2.0f64).prop_map(|(e, near)| {
            json!({"perspective": {"eye": [e[0], e[1], 4.0], "fov_y_deg": 45.0, "near": near, "far": 9.0}})
        }),
    ]
}

/// Raw screen triangles in and around a `w` x `h` frame, depth in [0, 1].
fn screen_mesh(w: u32, h: u32) -> impl Strategy<Value = Value> {
    let (w, h) = (f64::from(w), f64::from(h));
    (1usize..6).prop_flat_map(move |n| {
        let v = 3 * n;
        (
            proptest::collection::vec(
                (-8.0..w + 8.0, -8.0..h + 8.0, 0.0..=1.0f64).prop_map(|(x, y, z)| json!([x, y, z])),
                v,
            ),
            proptest::collection::vec(
                [-1.0..1.0f64, -1.0..1.0, 0.2..1.0].prop_map(|p| json!(p)),
                v,
            ),
            proptest::collection::vec([0..v, 0..v, 0..v].prop_map(|t| json!(t)), n),
        )
            .prop_map(|(p, nr, i)| {
                json!({"screen_triangles": {"positions": p, "normals": nr, "indices": i}})
            })
    })
}

/// A whole scene within the documented ranges: camera meshes, or screen triangles only.
fn scene() -> impl Strategy<Value = Value> {
    (8u32..=96, 8u32..=72).prop_flat_map(|(w, h)| {
        let meshes = prop_oneof![
            proptest::collection::vec(camera_mesh(), 1..=3),
            proptest::collection::vec(screen_mesh(w, h), 1..=2),
        ];
        (
            meshes,
            camera(),
            vec3(-1.0, 1.0),
            material(),
            proptest::collection::vec(material(), 0..=2),
        )
            .prop_map(move |(meshes, cam, light, mat, named)| {
                let mut light = light;
                light[2] = json!(light[2].as_f64().unwrap() + 1.5);
                let mut s = json!({"width": w, "height": h, "light": {"direction": light},
                                   "material": mat, "meshes": meshes});
                if !cam.is_null() {
                    s["camera"] = cam;
                }
                let names: Vec<String> = (0..named.len()).map(|i| format!("m{i}")).collect();
                s["materials"] = names
                    .iter()
                    .cloned()
                    .zip(named)
                    .collect::<serde_json::Map<_, _>>()
                    .into();
                if let Some(ms) = s["meshes"].as_array_mut() {
                    for (i, m) in ms.iter_mut().enumerate() {
                        if !names.is_empty() && i % 2 == 1 {
                            m["material"] = json!(names[i % names.len()]);
                        }
                    }
                }
                s
            })
    })
}

/// Every leaf of a JSON value, as the path of keys and indices to it.
fn leaves(v: &Value, path: &mut Vec<Value>, out: &mut Vec<Vec<Value>>) {
    match v {
        Value::Object(m) => m.iter().for_each(|(k, v)| {
            path.push(json!(k));
            out.push(path.clone());
            leaves(v, path, out);
            path.pop();
        }),
        Value::Array(a) => a.iter().enumerate().for_each(|(i, v)| {
            path.push(json!(i));
            out.push(path.clone());
            leaves(v, path, out);
            path.pop();
        }),
        _ => {}
    }
}

fn at_path<'a>(v: &'a mut Value, path: &[Value]) -> &'a mut Value {
    path.iter().fold(v, |v, k| match k {
        Value::String(s) => &mut v[s.as_str()],
        k => &mut v[k.as_u64().unwrap() as usize],
    })
}

/// The built-in spec with values replaced or removed at `picks` (see [`mutated_json`]).
fn mutated_spec(picks: &[(usize, u8, i64)]) -> String {
    mutated_json(BUILTIN_JSON, picks)
}

/// JSON `text` with values replaced or removed at `picks`: an index into the list of its
/// places, what to do there, and a number to put there (or the index of another place whose
/// value is copied).
fn mutated_json(text: &str, picks: &[(usize, u8, i64)]) -> String {
    let mut v: Value = serde_json::from_str(text).expect("JSON base");
    for &(at, what, n) in picks {
        let mut places = Vec::new();
        leaves(&v, &mut Vec::new(), &mut places);
        let path = places[at % places.len()].clone();
        let (parent, last) = path.split_at(path.len() - 1);
        let what = what % 8;
        if what == 6 {
            match at_path(&mut v, parent) {
                Value::Object(m) => {
                    m.remove(last[0].as_str().unwrap());
                }
                Value::Array(a) => {
                    a.remove(last[0].as_u64().unwrap() as usize);
                }
                _ => {}
            }
            continue;
        }
        // Another place's value (a register name, a mode, a width), for a copy.
        let other = at_path(
            &mut v.clone(),
            &places[n.unsigned_abs() as usize % places.len()],
        )
        .clone();
        let slot = at_path(&mut v, &path);
        *slot = match what {
            0 => json!(n),
            1 => json!(slot.as_i64().map_or(n, |x| x.saturating_add(n % 3))),
            2 => json!(slot.as_i64().map_or(n, |x| x.saturating_mul(2))),
            3 => json!([]),
            4 => json!(n.to_string()),
            5 => Value::Null,
            _ => other,
        };
    }
    v.to_string()
}

/// Words whose opcode field is mostly a defined opcode, so that they decode into commands.
fn words() -> impl Strategy<Value = Vec<u64>> {
    let spec = Spec::builtin();
    let op_shift = spec.bus.width - spec.bus.opcode_bits;
    let ops = 1u64 << spec.bus.opcode_bits;
    let word = prop_oneof![
        any::<u64>(),
        (0..ops, any::<u64>())
            .prop_map(move |(op, p)| (op << op_shift) | (p & ((1 << op_shift) - 1))),
        // Small payloads: small frames, spans, counts, table addresses.
        (0..ops, 0u64..256).prop_map(move |(op, p)| (op << op_shift) | p),
    ];
    proptest::collection::vec(word, 0..300)
}

/// An OBJ file: vertices (a few far out or not numbers), normals and texture coordinates,
/// faces mostly over the vertices there are (and some with every other index form: negative,
/// zero, out of range, with normals or texture coordinates), groups, material statements and
/// junk, in any order.
fn obj_text() -> impl Strategy<Value = String> {
    let coord = prop_oneof![
        100 => (-10.0..10.0f64).prop_map(|x| format!("{x}")),
        1 => prop_oneof![Just("nan"), Just("inf"), Just("1e39"), Just("-0"), Just("x"), Just("")]
            .prop_map(str::to_string),
    ];
    let vertex =
        proptest::collection::vec(coord.clone(), 3).prop_map(|c| format!("v {}", c.join(" ")));
    let normal =
        proptest::collection::vec(coord.clone(), 3).prop_map(|c| format!("vn {}", c.join(" ")));
    let index = prop_oneof![
        60 => (1i32..8).prop_map(|i| i.to_string()),
        1 => (-9i32..=0).prop_map(|i| i.to_string()),
        1 => (1i32..8, 1i32..4).prop_map(|(v, n)| format!("{v}//{n}")),
        1 => (1i32..8, 1i32..4, 1i32..4).prop_map(|(v, t, n)| format!("{v}/{t}/{n}")),
        1 => (1i32..8).prop_map(|v| format!("{v}/")),
        1 => (8i32..20).prop_map(|i| i.to_string()),
    ];
    let face = proptest::collection::vec(index, 3..6).prop_map(|i| format!("f {}", i.join(" ")));
    let other = prop_oneof![
        proptest::collection::vec(coord, 2).prop_map(|c| format!("vt {}", c.join(" "))),
        prop_oneof![
            Just("o part"),
            Just("g a b"),
            Just("s 1"),
            Just("s off"),
            Just("usemtl m"),
            Just("mtllib x.mtl"),
            Just("l 1 2"),
            Just("p 1"),
            Just("# comment"),
            Just(""),
            Just("\\"),
            Just("v"),
            Just("f"),
            Just("f 1 2"),
            Just("vn 0 0"),
            Just("\u{0}"),
        ]
        .prop_map(str::to_string),
    ];
    (
        proptest::collection::vec(vertex, 7..10),
        proptest::collection::vec(normal, 0..4),
        proptest::collection::vec(face, 1..8),
        proptest::collection::vec((any::<usize>(), other), 0..3),
    )
        .prop_map(|(v, n, f, others)| {
            let mut lines: Vec<String> = v.into_iter().chain(n).chain(f).collect();
            for (at, l) in others {
                lines.insert(at % (lines.len() + 1), l);
            }
            lines.join("\n")
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn mutated_scene_text_never_panics(
        base in any::<usize>(),
        picks in proptest::collection::vec((any::<usize>(), any::<u8>(), -70i64..70), 0..4),
        edits in proptest::collection::vec(edit(), 0..4),
    ) {
        let bases = scene_bases();
        let text = mutate(&mutated_json(&bases[base % bases.len()], &picks), &edits);
        fuzz::scene_text(&text, &fixtures());
    }

    #[test]
    fn mutated_spec_text_never_panics(
        picks in proptest::collection::vec((any::<usize>(), any::<u8>(), -70i64..70), 1..4),
        edits in proptest::collection::vec(edit(), 0..3),
    ) {
        let text = mutate(&mutated_spec(&picks), &edits);
        fuzz::spec_text(&text);
    }

    #[test]
    fn arbitrary_words_never_panic_and_the_fast_path_agrees(
        mem in (1u32..=64, 1u32..=64),
        words in words(),
        slices in proptest::collection::vec(1u64..500, 0..4),
    ) {
        fuzz::words(mem, &words, &slices);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn generated_obj_text_never_panics_and_keeps_the_promise(
        text in obj_text(),
        flags in any::<u8>(),
    ) {
        let dir = tempfile::tempdir().expect("temporary directory");
        if let Some(loaded) = fuzz::obj_bytes(text.as_bytes(), flags, dir.path()) {
            let r = fuzz::promise(&Spec::builtin(), &loaded.scene);
            prop_assert!(r.is_ok(), "{}\n{text}", r.unwrap_err());
        }
    }

    #[test]
    fn an_accepted_scene_keeps_the_promise(s in scene()) {
        let text = serde_json::to_string_pretty(&s).expect("json");
        let Some(loaded) = fuzz::scene_text(&text, &fixtures()) else {
            // Rejected (a camera that sees nothing, say): a clear error is a pass.
            return Ok(());
        };
        let r = fuzz::promise(&Spec::builtin(), &loaded.scene);
        prop_assert!(r.is_ok(), "{}\n{text}", r.unwrap_err());
    }
}

#[test]
fn the_generators_reach_accepted_inputs() {
    // The properties are not vacuous: of a fixed sample, many mutated scenes and specs are
    // still accepted, most generated scenes are, and some generated OBJ files are.
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let bases = scene_bases();
    let (mut scenes, mut specs, mut generated, mut objs) = (0, 0, 0, 0);
    let dir = tempfile::tempdir().expect("temporary directory");
    for i in 0..100 {
        let p = proptest::collection::vec((any::<usize>(), any::<u8>(), -70i64..70), 1..2)
            .new_tree(&mut runner)
            .unwrap()
            .current();
        let text = mutated_json(&bases[i % bases.len()], &p);
        scenes += fuzz::scene_text(&text, &fixtures()).is_some() as usize;
        specs += fuzz::spec_text(&mutated_spec(&p)) as usize;
        let s = scene().new_tree(&mut runner).unwrap().current();
        generated += fuzz::scene_text(&s.to_string(), &fixtures()).is_some() as usize;
        let o = obj_text().new_tree(&mut runner).unwrap().current();
        objs += fuzz::obj_bytes(o.as_bytes(), 0, dir.path()).is_some() as usize;
    }
    assert!(
        scenes >= 20 && specs >= 10 && generated >= 70 && objs >= 20,
        "accepted: mutated scenes {scenes}, mutated specs {specs}, generated scenes {generated}, \
         OBJ files {objs} (of 100 each)"
    );
}

/// The seeds and every committed finding of the fuzz harness (`fuzz/seeds/<target>/`,
/// `fuzz/regressions/<target>/`) through their target's property: the regression tests of the
/// fixed findings (docs/fuzzing.md). Findings in code other branches own wait, with their
/// description, in `fuzz/regressions/open/`, which this does not replay.
#[test]
fn fuzz_seeds_and_regressions_pass() {
    let fuzz_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz");
    let scratch = tempfile::tempdir().expect("temporary directory");
    let mut replayed = Vec::new();
    for kind in ["seeds", "regressions"] {
        for target in fuzz::TARGETS {
            let Ok(entries) = std::fs::read_dir(fuzz_dir.join(kind).join(target)) else {
                continue;
            };
            let mut files: Vec<PathBuf> = entries.map(|e| e.expect("entry").path()).collect();
            files.sort();
            for f in files
                .iter()
                .filter(|f| f.extension() != Some("md".as_ref()))
            {
                let bytes = std::fs::read(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
                fuzz::run(target, &bytes, &fixtures(), scratch.path());
                replayed.push(format!("{kind}/{target}"));
            }
        }
    }
    for target in fuzz::TARGETS {
        let seeds = format!("seeds/{target}");
        assert!(
            replayed.contains(&seeds),
            "no seeds for target {target}: run write_fuzz_seeds"
        );
    }
}

/// The seed corpora of the cargo-fuzz targets, from the repository's files: the built-in
/// scenes and a corpus scene, the built-in spec, the built-in `triangle` scene's command
/// streams (every method, most of the power table left out) in the words target's layout, and small OBJ files.
#[test]
#[ignore = "writes fuzz/seeds/; run with --ignored write_fuzz_seeds"]
fn write_fuzz_seeds() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/seeds");
    let write = |target: &str, name: &str, bytes: &[u8]| {
        let dir = root.join(target);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(name), bytes).unwrap();
    };
    for (name, _) in shadelsi_scene::builtin_list() {
        write(
            "scene",
            &format!("{name}.json"),
            shadelsi_scene::builtin_json(name).unwrap().as_bytes(),
        );
    }
    write(
        "scene",
        "spot-on-fixture.json",
        corpus_scene_on_fixture().as_bytes(),
    );
    write("spec", "shadelsi.json", BUILTIN_JSON.as_bytes());
    let spec = Spec::builtin();
    let scene = shadelsi_scene::builtin("triangle").unwrap();
    for m in Method::ALL {
        let s = setup(&spec, &scene, m, SetupOptions::default()).unwrap();
        // Frame memory 64x48 (1 + b % 64), slices of 1 + 5 * 20 and 1 + 63 clocks (the layout
        // of `shadelsi_suite::fuzz::run`).
        // The power table's words but the first few dropped (a few KB a seed; the table
        // then holds zeros past them, which the chip takes as any other value).
        let op = |w: u64| w >> (spec.bus.width - spec.bus.opcode_bits);
        let table = [spec.opcodes.table, spec.opcodes.table_pair].map(u64::from);
        let mut tables = 0;
        let kept = s.words.iter().filter(|&&w| {
            let t = table.contains(&op(w));
            tables += usize::from(t);
            !t || tables <= 8
        });
        let mut bytes = vec![63, 47, 20, 63];
        bytes.extend(kept.flat_map(|w| w.to_le_bytes()));
        write("words", &format!("triangle-{}.bin", m.name()), &bytes);
    }
    let fixture = std::fs::read(fixtures().join("mesh.obj")).unwrap();
    let mut obj = vec![0u8];
    obj.extend(&fixture);
    write("obj", "tetra.obj", &obj);
    for (name, flags, text) in OBJ_SEEDS {
        let mut b = vec![*flags];
        b.extend(text.as_bytes());
        write("obj", name, &b);
    }
}

/// Small OBJ files for the OBJ target's seeds (after the flags byte): normals and texture
/// coordinates, polygons, negative indices, two objects.
const OBJ_SEEDS: &[(&str, u8, &str)] = &[
    (
        "quad-vt-vn.obj",
        0,
        "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n\
         f 1/1/1 2/2/1 3/3/1 4/4/1\n",
    ),
    (
        "pentagon-negative.obj",
        1,
        "v 0 1 0\nv -0.95 0.31 0\nv -0.59 -0.81 0\nv 0.59 -0.81 0\nv 0.95 0.31 0\n\
         f -5 -4 -3 -2 -1\n",
    ),
    (
        "two-objects-crease.obj",
        6,
        "o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\no b\nv 0 0 1\nv 1 0 1\nv 0 1 1\nvn 0 0 1\n\
         f 4//1 5//1 6//1\ns 1\nusemtl m\nf 1 2 6\n",
    ),
];
