//! A tiny grid end to end (built-in scenes, small frames, no yosys): a point per line with
//! the figures of `shadelsi_lab::compare`, an invalid variant reported with its reason,
//! determinism, resume after a torn and a truncated file, shard merge equality, the area
//! cache, the frontier, and grid errors that name the file and place.

use shadelsi_explore::area::{rtl_key, seed_cache, Area, Cells};
use shadelsi_explore::grid::Grid;
use shadelsi_explore::point::{Record, Status};
use shadelsi_explore::run::{run, Options, Shard};
use shadelsi_explore::{frontier, plot, store, ExploreError};
use shadelsi_lab::compare::{compare, Against};
use shadelsi_setup::Method;
use shadelsi_spec::Spec;
use std::path::{Path, PathBuf};

const GRID: &str = r#"{
  "specs": [{ "id": "paper" }],
  "variants": [
    { "id": "base" },
    { "id": "queue1", "set": { "timing.span_queue": 1 } },
    { "id": "queue0", "set": { "timing.span_queue": 0 } },
    { "id": "d30", "frac": { "d": 30 } }
  ],
  "methods": ["gouraud", "kai-cubic"],
  "scenes": ["triangle", "coarse"],
  "area": false
}"#;

fn grid(text: &str) -> Grid {
    Grid::parse(text, "tiny.json", Path::new(".")).unwrap()
}

fn opts(out: &Path, jobs: usize, shard: Shard) -> Options {
    Options {
        out: out.to_path_buf(),
        jobs,
        shard,
        cache: None,
        area: true,
    }
}

fn full(g: &Grid, dir: &Path, name: &str, jobs: usize) -> (PathBuf, Vec<Record>) {
    let out = dir.join(name);
    let s = run(g, &opts(&out, jobs, Shard::ALL), &|_, _| {}).unwrap();
    (out, s.records)
}

/// The files are equal; else the first differing line of each.
fn same_lines(a: &Path, b: &Path) {
    let (ta, tb) = (
        std::fs::read_to_string(a).unwrap(),
        std::fs::read_to_string(b).unwrap(),
    );
    if let Some((x, y)) = ta.lines().zip(tb.lines()).find(|(x, y)| x != y) {
        panic!("{} and {} differ:\n{x}\n{y}", a.display(), b.display());
    }
    assert_eq!(ta, tb);
}

#[test]
fn points_carry_the_lab_comparison_and_invalid_variants_their_reason() {
    let g = grid(GRID);
    let dir = tempfile::tempdir().unwrap();
    let (_, recs) = full(&g, dir.path(), "a.jsonl", 2);
    assert_eq!(recs.len(), 4 * 2 * 2);
    assert_eq!(
        recs.iter().map(|r| r.index).collect::<Vec<_>>(),
        (0..16).collect::<Vec<_>>()
    );
    // Point 2 is paper/base, kai-cubic, triangle: the figures are compare's.
    let r = &recs[2];
    assert_eq!(
        (r.spec.id.as_str(), r.method.as_str(), r.scene.as_str()),
        ("paper/base", "kai-cubic", "triangle")
    );
    let scene = shadelsi_scene::resolve("triangle").unwrap();
    let c = compare(&Spec::builtin(), &scene, Method::KaiCubic, Against::Phong).unwrap();
    assert_eq!(r.status, Status::Ok);
    assert_eq!(r.clocks, Some(c.model.counters.clocks));
    assert_eq!(r.words, Some(c.model.counters.words));
    assert_eq!(r.pixels, Some(c.model.counters.pixels));
    assert_eq!(r.error_max, Some(c.diff.max_abs));
    assert_eq!(r.error_mean, Some(c.diff.mean_abs));
    assert_eq!(
        r.spec.hash.as_deref(),
        Some(shadelsi_explore::variant::spec_hash(&Spec::builtin()).as_str())
    );
    assert_eq!(r.area_note.as_deref(), Some(shadelsi_explore::area::OFF));
    // The one-entry span queue changes the clocks, not the pixels.
    let q = recs
        .iter()
        .find(|x| x.spec.id == "paper/queue1" && x.method == "kai-cubic" && x.scene == "coarse")
        .unwrap();
    let b = recs
        .iter()
        .find(|x| x.spec.id == "paper/base" && x.method == "kai-cubic" && x.scene == "coarse")
        .unwrap();
    assert_eq!(q.pixels, b.pixels);
    assert!(q.clocks > b.clocks, "{:?} {:?}", q.clocks, b.clocks);
    // The invalid variant: every point of it, with the validator's reason, nothing measured.
    let inv: Vec<&Record> = recs
        .iter()
        .filter(|x| x.spec.id == "paper/queue0")
        .collect();
    assert_eq!(inv.len(), 4);
    for x in inv {
        assert_eq!(x.status, Status::Invalid);
        assert_eq!(
            x.reason.as_deref(),
            Some("paper/queue0: field `timing.span_queue`: expected 1 to 64 spans, got 0")
        );
        assert_eq!((x.clocks, x.spec.hash.as_ref()), (None, None));
    }
    let md = frontier::markdown(&recs);
    assert!(
        md.contains("invalid: paper/queue0: field `timing.span_queue`"),
        "{md}"
    );
}

#[test]
fn runs_are_deterministic_and_resume_after_a_torn_or_truncated_file() {
    let g = grid(GRID);
    let dir = tempfile::tempdir().unwrap();
    let (a, _) = full(&g, dir.path(), "a.jsonl", 1);
    let (b, _) = full(&g, dir.path(), "b.jsonl", 3);
    let bytes = std::fs::read(&a).unwrap();
    assert_eq!(
        bytes,
        std::fs::read(&b).unwrap(),
        "jobs 1 and 3 give the same file"
    );
    // Interrupted after 5 whole lines and half of the sixth.
    let lines: Vec<&[u8]> = bytes.split_inclusive(|&c| c == b'\n').collect();
    let mut cut: Vec<u8> = lines[..5].concat();
    cut.extend_from_slice(&lines[5][..lines[5].len() / 2]);
    let c = dir.path().join("c.jsonl");
    std::fs::write(&c, &cut).unwrap();
    let s = run(&g, &opts(&c, 2, Shard::ALL), &|_, _| {}).unwrap();
    assert_eq!(
        (s.skipped, s.ran, s.torn),
        (5, 11, (lines[5].len() / 2) as u64)
    );
    assert_eq!(
        std::fs::read(&c).unwrap(),
        bytes,
        "the resumed file equals the full run"
    );
    // A finished file: nothing to run.
    let s = run(&g, &opts(&c, 2, Shard::ALL), &|_, _| {}).unwrap();
    assert_eq!((s.skipped, s.ran, s.torn), (16, 0, 0));
    // A complete line that is not a record is an error naming the file and line.
    std::fs::write(&c, [lines[0], b"{\"index\": 1}\n"].concat()).unwrap();
    let e = run(&g, &opts(&c, 2, Shard::ALL), &|_, _| {}).unwrap_err();
    assert!(matches!(&e, ExploreError::Json { line: 2, .. }), "{e}");
}

#[test]
fn shards_merge_to_the_single_run() {
    let g = grid(GRID);
    let dir = tempfile::tempdir().unwrap();
    let (one, recs) = full(&g, dir.path(), "one.jsonl", 2);
    let mut parts = Vec::new();
    let mut counts = Vec::new();
    for k in 1..=3 {
        let p = dir.path().join(format!("part-{k}.jsonl"));
        let s = run(&g, &opts(&p, 1, Shard { k, n: 3 }), &|_, _| {}).unwrap();
        assert!(s.records.iter().all(|r| r.index % 3 == k - 1));
        counts.push(s.points);
        parts.push(p);
    }
    assert_eq!(counts, vec![6, 5, 5]);
    let paths: Vec<&Path> = parts.iter().map(PathBuf::as_path).collect();
    let (merged, torn) = store::merge(&paths).unwrap();
    assert_eq!(torn, 0);
    let m = dir.path().join("merged.jsonl");
    store::write_sorted(&m, &merged).unwrap();
    assert_eq!(std::fs::read(&m).unwrap(), std::fs::read(&one).unwrap());
    let merged = store::records(&merged);
    assert_eq!(merged, recs);
    assert_eq!(frontier::markdown(&merged), frontier::markdown(&recs));
    assert_eq!(plot::png(&merged).unwrap(), plot::png(&recs).unwrap());
    // A shard's file resumed into the whole grid, out of order before the final sort.
    let s = run(&g, &opts(&parts[1], 2, Shard::ALL), &|_, _| {}).unwrap();
    assert_eq!((s.skipped, s.ran), (5, 11));
    assert_eq!(
        std::fs::read(&parts[1]).unwrap(),
        std::fs::read(&one).unwrap()
    );
    // A grid with one more method (first, so every index moves) resumes from this file and
    // ends as a fresh run of it.
    let grown = grid(&GRID.replace("[\"gouraud\",", "[\"kai-quad\", \"gouraud\","));
    let (fresh, _) = full(&grown, dir.path(), "fresh.jsonl", 2);
    let resumed = dir.path().join("resumed.jsonl");
    std::fs::copy(&one, &resumed).unwrap();
    let s = run(&grown, &opts(&resumed, 2, Shard::ALL), &|_, _| {}).unwrap();
    assert_eq!((s.skipped, s.ran), (16, 8));
    same_lines(&resumed, &fresh);
    // A file of another grid is refused, not mixed in.
    let other = grid(&GRID.replace("\"d30\"", "\"d31\""));
    let e = run(&other, &opts(&one, 1, Shard::ALL), &|_, _| {}).unwrap_err();
    assert!(e.to_string().contains("not a point of this grid"), "{e}");
}

#[test]
fn the_area_comes_from_the_cache_of_the_generated_rtl() {
    let g = grid(
        &GRID
            .replace("\"area\": false", "\"area\": true")
            .replace(
                r#"{ "id": "queue1", "set": { "timing.span_queue": 1 } },"#,
                "",
            )
            .replace(
                r#"{ "id": "d30", "frac": { "d": 30 } }"#,
                r#"{ "id": "slow", "set": { "clock.period_ns": 1000 } }"#,
            )
            .replace(
                r#"{ "id": "queue0", "set": { "timing.span_queue": 0 } },"#,
                "",
            ),
    );
    let dir = tempfile::tempdir().unwrap();
    let cache = dir.path().join("cache");
    let (s0, s1) = (
        g.specs[0].spec.as_ref().unwrap(),
        g.specs[1].spec.as_ref().unwrap(),
    );
    assert_ne!(g.specs[0].hash, g.specs[1].hash, "two specs");
    let rtl0 = shadelsi_rtl::generate(s0).unwrap();
    let key = rtl_key(&rtl0);
    assert_eq!(
        rtl_key(&shadelsi_rtl::generate(s1).unwrap()),
        key,
        "the clock period does not change the RTL: one entry"
    );
    let seeded = seed_cache(
        &cache,
        s0,
        Cells {
            cells: 1234,
            flip_flops: 56,
        },
    )
    .unwrap();
    assert_eq!(seeded, key);
    // A change of the generated Verilog (a generator change) misses the entry.
    let mut changed = rtl0.clone();
    let chip = changed
        .files
        .iter_mut()
        .find(|f| f.name == "shadelsi_chip.v")
        .unwrap();
    chip.text.push_str("// generator changed\n");
    let missed = rtl_key(&changed);
    assert_ne!(missed, key, "a changed RTL text is another key");
    assert!(!Area::cache_file(&cache, &missed).exists());
    let out = dir.path().join("a.jsonl");
    let o = Options {
        cache: Some(cache),
        ..opts(&out, 2, Shard::ALL)
    };
    let s = run(&g, &o, &|_, _| {}).unwrap();
    assert_eq!(s.records.len(), 8);
    for r in &s.records {
        assert_eq!(
            (r.cells, r.flip_flops, r.area_note.as_ref()),
            (Some(1234), Some(56), None),
            "{r:?}"
        );
    }
}

#[test]
fn the_frontier_keeps_the_undominated_points_of_each_scene() {
    let g = grid(GRID);
    let dir = tempfile::tempdir().unwrap();
    let (_, recs) = full(&g, dir.path(), "a.jsonl", 2);
    let mut v: Vec<Record> = recs
        .iter()
        .filter(|r| r.is_ok() && r.scene == "coarse")
        .take(4)
        .cloned()
        .collect();
    let set =
        |r: &mut Record, p: f64, e: f64| (r.pixels_per_clock, r.error_mean) = (Some(p), Some(e));
    set(&mut v[0], 0.9, 2.0); // fast, coarse
    set(&mut v[1], 0.5, 0.5); // slow, fine
    set(&mut v[2], 0.5, 2.0); // dominated by both
    set(&mut v[3], 0.9, 2.0); // a tie with the first: both stay
    let mut other = v[2].clone();
    other.scene = "elsewhere".into(); // alone in its scene
    v.push(other);
    assert_eq!(frontier::frontier(&v), vec![true, true, false, true, true]);
    v[1].status = Status::Failed;
    assert_eq!(
        frontier::frontier(&v),
        vec![true, false, false, true, true],
        "a failed point is off, the slow one is still dominated"
    );
    v[0].status = Status::Failed;
    v[3].status = Status::Invalid;
    assert_eq!(
        frontier::frontier(&v),
        vec![false, false, true, false, true]
    );
}

#[test]
fn grid_errors_name_the_file_and_place() {
    let e = |t: &str| {
        Grid::parse(t, "g.json", Path::new("."))
            .unwrap_err()
            .to_string()
    };
    assert_eq!(
        e(&GRID.replace("\"kai-cubic\"", "\"kai-cubix\"")),
        format!(
            "g.json: field `methods[1]`: unknown method `kai-cubix`, expected one of {}",
            Method::names()
        )
    );
    assert!(
        e("{\n  \"specs\": 3\n}").starts_with("g.json:2:12: invalid type"),
        "{}",
        e("{\n  \"specs\": 3\n}")
    );
    assert!(e(&GRID.replace("\"variants\"", "\"variant\"")).contains("unknown field `variant`"));
    assert!(
        !e("{\n  \"specs\": 3\n}").contains(" at line "),
        "the place once"
    );
    // A `set` path the spec does not have is the grid's error, not an invalid point.
    assert_eq!(
        e(&GRID.replace("timing.span_queue\": 1", "timing.span_queu\": 1")),
        "g.json: field `variants[1].set.timing.span_queu`: the spec has no `timing.span_queu` (base spec `paper`)"
    );
    assert_eq!(
        e(&GRID.replace("timing.span_queue\": 1", "timingg.span_queue\": 1")),
        "g.json: field `variants[1].set.timingg.span_queue`: the spec has no `timingg` (base spec `paper`)"
    );
    // A field the spec leaves out at its default is known; a bad value is the point's reason.
    let g = grid(&GRID.replace(
        r#"{ "id": "base" },"#,
        r#"{ "id": "base" }, { "id": "dense", "set": { "bus.packing": "dense" } }, { "id": "badval", "set": { "bus.width": "wide" } },"#,
    ));
    assert!(g.specs[1].spec.is_ok(), "{:?}", g.specs[1].spec);
    let reason = g.specs[2].spec.as_ref().unwrap_err();
    assert!(reason.starts_with("paper/badval: invalid type"), "{reason}");
    assert!(
        !reason.contains(" at line "),
        "no place in the explorer's JSON: {reason}"
    );
    assert_eq!(
        e(&GRID.replace("\"d30\"", "\"base\"")),
        "g.json: field `variants[3].id`: `base` is used twice"
    );
    assert_eq!(
        e(&GRID.replace("\"frac\": { \"d\"", "\"frac\": { \"q\"")),
        "g.json: field `variants[3].frac.q`: expected a register group: d, s or depth"
    );
    assert!(e(&GRID.replace("\"coarse\"", "\"nowhere.json\""))
        .starts_with("g.json: field `scenes[1]`: "));
    assert_eq!(
        e(&GRID.replace("\"gouraud\", \"kai-cubic\"", "")),
        "g.json: field `methods`: expected at least one entry"
    );
}

#[test]
fn the_grid_sets_kai_adaptive_bound_and_the_record_says_it() {
    use shadelsi_explore::point::{measure, BoundDef};
    use shadelsi_setup::adaptive::{Bound, DEFAULT_BOUND};
    let text = GRID.replace("\"kai-cubic\"", "\"kai-adaptive\"");
    let g = grid(&text);
    assert_eq!(
        g.methods[1],
        Method::KaiAdaptive(DEFAULT_BOUND),
        "absent: default"
    );
    let g2 = grid(&text.replace(
        "\"area\": false",
        "\"area\": false, \"adaptive_bound\": { \"max\": 2, \"mean\": 0.25, \"edge\": 1 }",
    ));
    let b = Bound::new(2, 0.25, 1.0).unwrap();
    assert_eq!(g2.methods[1], Method::KaiAdaptive(b));
    let p = *g2.points().iter().find(|p| p.method == 1).unwrap();
    let area = shadelsi_explore::area::Area::new(false, None);
    let r = measure(&g2, &p, &area);
    assert_eq!(r.adaptive_bound, Some(BoundDef::of(b)));
    assert_eq!(r.key(), g2.key(&p), "the record's key is the grid's");
    assert_ne!(g2.key(&p), g.key(&p), "another bound, another point");
    let line = store::line(&r);
    assert!(
        line.contains("\"adaptive_bound\":{\"max\":2,\"mean\":0.25,\"edge\":1.0}"),
        "{line}"
    );
    let r0 = measure(&g2, &g2.points()[0], &area);
    assert_eq!(r0.adaptive_bound, None, "gouraud has no bound");
    assert!(!store::line(&r0).contains("adaptive_bound"));
}

#[test]
fn a_variant_that_gives_a_spec_already_in_the_grid_is_not_a_point_of_its_own() {
    let queue = Spec::builtin().timing.span_queue;
    let text = format!(
        r#"{{
  "specs": [{{ "id": "paper" }}],
  "variants": [
    {{ "id": "base" }},
    {{ "id": "same", "set": {{ "timing.span_queue": {queue} }} }},
    {{ "id": "queue1", "set": {{ "timing.span_queue": 1 }} }},
    {{ "id": "again", "set": {{ "timing.span_queue": 1 }} }}
  ],
  "methods": ["gouraud"],
  "scenes": ["triangle"],
  "area": false
}}"#
    );
    let g = grid(&text);
    let ids: Vec<&str> = g.specs.iter().map(|s| s.id.as_str()).collect();
    assert_eq!(ids, ["paper/base", "paper/queue1"]);
    assert_eq!(
        g.same_as,
        [
            ("paper/same".to_string(), "paper/base".to_string()),
            ("paper/again".to_string(), "paper/queue1".to_string())
        ]
    );
    assert_eq!(g.points().len(), 2);
}
