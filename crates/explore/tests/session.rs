//! `session::explore`, the call `shadelsi explore` makes: a grid run in shards and merged gives
//! the three files of a single run byte for byte (points, table, plot).

use shadelsi_explore::grid::Grid;
use shadelsi_explore::run::{Options, Shard};
use shadelsi_explore::session::{default_cache, explore, Job};
use std::path::{Path, PathBuf};

const GRID: &str = r#"{
  "specs": [{ "id": "paper" }],
  "variants": [{ "id": "base" }, { "id": "queue1", "set": { "timing.span_queue": 1 } }, { "id": "bad", "set": { "bus.width": 16 } }],
  "methods": ["gouraud", "kai-quad"],
  "scenes": ["triangle", "coarse"],
  "area": false
}"#;

fn options(out: &Path, shard: Shard) -> Options {
    Options {
        out: out.to_path_buf(),
        jobs: 2,
        shard,
        cache: None,
        area: false,
    }
}

#[test]
fn shards_merged_give_the_three_files_of_one_run() {
    let g = Grid::parse(GRID, "g.json", Path::new(".")).unwrap();
    let d = tempfile::tempdir().unwrap();
    let one = d.path().join("one.jsonl");
    let job = Job::Run {
        grid: &g,
        options: options(&one, Shard::ALL),
    };
    let single = explore(job, None, None, &|_, _| {}).unwrap();
    assert_eq!(single.records.len(), 12);
    assert_eq!(single.table, d.path().join("one.md"));
    assert_eq!(single.png, d.path().join("one.png"));
    let mut parts = Vec::new();
    for k in [2, 1] {
        let p = d.path().join(format!("part-{k}.jsonl"));
        let job = Job::Run {
            grid: &g,
            options: options(&p, Shard { k, n: 2 }),
        };
        assert_eq!(
            explore(job, None, None, &|_, _| {}).unwrap().records.len(),
            6
        );
        parts.push(p);
    }
    let all = d.path().join("all.jsonl");
    let (table, png) = (d.path().join("t.md"), d.path().join("p.png"));
    let job = Job::Merge {
        paths: parts,
        out: all.clone(),
    };
    let merged = explore(job, Some(table.clone()), Some(png.clone()), &|_, _| {}).unwrap();
    assert!(merged.run.is_none());
    assert_eq!(merged.torn_files, 0);
    assert_eq!(merged.records, single.records);
    let bytes = |p: &PathBuf| std::fs::read(p).unwrap();
    assert!(bytes(&all) == bytes(&one), "points");
    assert!(bytes(&table) == bytes(&single.table), "table");
    assert!(bytes(&png) == bytes(&single.png), "plot");
    assert_eq!(default_cache(&all), d.path().join("explore-cache"));
    assert_eq!(
        default_cache(Path::new("x.jsonl")),
        PathBuf::from("./explore-cache")
    );
}
