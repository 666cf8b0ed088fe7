//! The report generator: every table and figure of docs/results.md and docs/paper.md, rebuilt
//! from the current code. A table lives in its doc between `<!-- generated:NAME -->` and
//! `<!-- end:NAME -->`; the prose around the markers is kept by hand. [`SECTIONS`] is the one
//! list of sections: which doc, whether the staleness check re-runs it (everything that runs
//! in seconds and does not depend on timing), and where its content comes from, a library call
//! of this crate or a `shadelsi` subcommand (for logic that still lives in the CLI: sweep,
//! bench).

use crate::ledger;
use crate::scenes::{self, Cell};
use crate::{curve, figures, scanline};
use shadelsi_reference::machband;
use shadelsi_reference::RefMethod;
use shadelsi_scene::ScreenScene;
use shadelsi_spec::Spec;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The docs the report writes, relative to the repository root.
pub const RESULTS: &str = "docs/results.md";
pub const PAPER: &str = "docs/paper.md";

/// Where a section's content comes from.
#[derive(Clone, Copy)]
pub enum Source {
    /// A function of this crate.
    Lib(fn(&mut Ctx) -> Result<String, String>),
    /// `shadelsi ARGS` run in the repository root; its stdout, fenced as a code block.
    Cli(&'static [&'static str]),
    /// `shadelsi bench` figures (timing: reported, never checked).
    Bench,
    /// Other timing figures, from a function of this crate (reported, never checked).
    Timed(fn(&mut Ctx) -> Result<String, String>),
    /// The commit line.
    Commit,
}

/// One generated block.
#[derive(Clone, Copy)]
pub struct Section {
    pub name: &'static str,
    pub doc: &'static str,
    /// Re-run by `shadelsi report --check` (the staleness test).
    pub checked: bool,
    pub source: Source,
}

const fn lib(
    name: &'static str,
    doc: &'static str,
    f: fn(&mut Ctx) -> Result<String, String>,
) -> Section {
    Section {
        name,
        doc,
        checked: true,
        source: Source::Lib(f),
    }
}

/// Every generated block, in the order they are built.
pub const SECTIONS: &[Section] = &[
    Section {
        name: "commit",
        doc: RESULTS,
        checked: false,
        source: Source::Commit,
    },
    lib("compare-same", RESULTS, |c| {
        c.cells().map(|(k, s)| scenes::compare_same_markdown(k, s))
    }),
    lib("compare-phong", RESULTS, |c| {
        c.cells().map(|(k, s)| scenes::compare_phong_markdown(k, s))
    }),
    lib("corpus-same", RESULTS, |c| {
        c.corpus_cells()
            .map(|(k, s)| scenes::compare_same_markdown(k, s))
    }),
    lib("corpus-phong", RESULTS, |c| {
        c.corpus_cells()
            .map(|(k, s)| scenes::compare_phong_markdown(k, s))
    }),
    lib("machband", RESULTS, machband_section),
    Section {
        name: "sweep-d",
        doc: RESULTS,
        checked: true,
        source: Source::Cli(&[
            "sweep",
            "--group",
            "d",
            "--bits",
            "16..44",
            "--out",
            "docs/img/sweep-d.png",
        ]),
    },
    Section {
        name: "sweep-s",
        doc: RESULTS,
        checked: true,
        source: Source::Cli(&[
            "sweep",
            "--group",
            "s",
            "--bits",
            "19..58",
            "--out",
            "docs/img/sweep-s.png",
        ]),
    },
    Section {
        name: "sweep-depth",
        doc: RESULTS,
        checked: true,
        source: Source::Cli(&[
            "sweep",
            "--group",
            "depth",
            "--bits",
            "24..48",
            "--out",
            "docs/img/sweep-depth.png",
        ]),
    },
    Section {
        name: "bench",
        doc: RESULTS,
        checked: false,
        source: Source::Bench,
    },
    Section {
        name: "waveforms-corpus",
        doc: RESULTS,
        checked: false,
        source: Source::Timed(|c| {
            let rows = ledger::frame_trace_rows(&c.spec, &c.root.join(CORPUS))?;
            Ok(ledger::frame_trace_markdown(&rows, CORPUS))
        }),
    },
    Section {
        name: "trace-instructions",
        doc: RESULTS,
        checked: false,
        source: Source::Timed(|c| crate::callgrind::markdown(&c.root)),
    },
    lib("throughput", RESULTS, |c| {
        c.cells().map(|(k, s)| scenes::throughput_markdown(k, s))
    }),
    lib("throughput-corpus", RESULTS, |c| {
        let rows = ledger::corpus_rows(&c.spec, &c.root.join(CORPUS))?;
        Ok(ledger::corpus_markdown(&rows, CORPUS))
    }),
    lib("throughput-corpus-2", RESULTS, |c| {
        let second = Spec::load(&c.root.join(ledger::SECOND_SPEC)).map_err(|e| e.to_string())?;
        let specs = [c.spec.clone(), second];
        let rows = ledger::corpus_spec_rows(&specs, &c.root.join(CORPUS))?;
        Ok(ledger::corpus_spec_markdown(&specs, &rows, CORPUS))
    }),
    lib("adaptive-corpus", RESULTS, |c| {
        let rows = crate::adaptive::corpus_rows(&c.spec, &c.root.join(CORPUS))?;
        Ok(crate::adaptive::markdown(&rows))
    }),
    lib("throughput-stress", RESULTS, |c| {
        c.stress().map(|v| ledger::stress_markdown(&v))
    }),
    lib("explore-corpus", RESULTS, explore_section),
    Section {
        name: "commit",
        doc: PAPER,
        checked: false,
        source: Source::Commit,
    },
    lib("curve", PAPER, curve_section),
    lib("figure1", PAPER, figure1_section),
    lib("scanline", PAPER, scanline_section),
    lib("scanline-2d", PAPER, |c| {
        c.machband().map(ledger::two_d_markdown)
    }),
    lib("ledger", PAPER, ledger::ledger_markdown),
];

/// The real meshes' scene files, relative to the repository root (optional).
pub const CORPUS: &str = "tests/corpus";

/// The angles of the curve table (the issue's `--angles` example).
pub const CURVE_ANGLES: [f64; 6] = [10.0, 20.0, 30.0, 45.0, 60.0, 90.0];

/// Image files of the report, relative to the repository root.
pub const IMG_CURVE: &str = "docs/img/curve-error.png";
pub const IMG_FIGURE1: &str = "docs/img/figure1-normal-path.png";
pub const IMG_SCANLINE: &str = "docs/img/figure2-3-scanline.png";

/// What the sections share: the spec, the built-in scenes, results computed once, and the
/// files to write.
pub struct Ctx {
    pub root: PathBuf,
    pub exe: Option<PathBuf>,
    /// A check writes no file: a subcommand's `--out` goes to a temporary directory.
    pub check: bool,
    pub spec: Spec,
    pub scenes: Vec<ScreenScene>,
    cells: Option<Vec<Cell>>,
    /// The corpus's full-HD scenes, with every method (computed once).
    corpus: Option<(Vec<ScreenScene>, Vec<Cell>)>,
    mach: Option<Vec<machband::MachTable>>,
    stress: Option<Vec<ledger::StressRow>>,
    /// Files to write (relative path, bytes), written only when the report is not a check.
    pub files: Vec<(String, Vec<u8>)>,
}

impl Ctx {
    pub fn new(root: &Path, exe: Option<PathBuf>) -> Result<Ctx, String> {
        Ok(Ctx {
            root: root.to_path_buf(),
            exe,
            check: false,
            spec: Spec::builtin(),
            scenes: scenes::builtin_scenes()?,
            cells: None,
            corpus: None,
            mach: None,
            stress: None,
            files: Vec::new(),
        })
    }
    /// Every built-in scene with every chip method on the model (computed once).
    pub fn cells(&mut self) -> Result<(&[Cell], &[ScreenScene]), String> {
        if self.cells.is_none() {
            self.cells = Some(scenes::cells(&self.spec, &self.scenes)?);
        }
        Ok((self.cells.as_deref().unwrap_or(&[]), &self.scenes))
    }
    /// The corpus scenes at 1920x1080 with every chip method on the model (computed once).
    pub fn corpus_cells(&mut self) -> Result<(&[Cell], &[ScreenScene]), String> {
        if self.corpus.is_none() {
            let scenes = ledger::corpus_full_hd(&self.root.join(CORPUS))?;
            let cells = scenes::cells(&self.spec, &scenes)?;
            self.corpus = Some((scenes, cells));
        }
        let (scenes, cells) = self
            .corpus
            .as_ref()
            .map_or((&[][..], &[][..]), |(s, c)| (&s[..], &c[..]));
        Ok((cells, scenes))
    }
    /// The Mach-band table of every built-in scene, every method and Phong (computed once).
    pub fn machband(&mut self) -> Result<&[machband::MachTable], String> {
        if self.mach.is_none() {
            let m = RefMethod::all();
            self.mach = Some(self.scenes.iter().map(|s| machband::table(s, &m)).collect());
        }
        Ok(self.mach.as_deref().unwrap_or(&[]))
    }
    /// The bus-bound synthetic stress meshes' pixels per clock (computed once).
    pub fn stress(&mut self) -> Result<Vec<ledger::StressRow>, String> {
        if self.stress.is_none() {
            self.stress = Some(ledger::stress_rows(&self.spec)?);
        }
        Ok(self.stress.clone().unwrap_or_default())
    }
}

fn machband_section(c: &mut Ctx) -> Result<String, String> {
    let t = c.machband()?;
    Ok(t.iter()
        .map(scenes::machband_markdown)
        .collect::<Vec<_>>()
        .join("\n"))
}

/// The explorer's corpus grid, its committed result and its plot (relative to the root).
pub const EXPLORE_GRID: &str = "docs/explore/corpus-grid.json";
pub const EXPLORE_JSONL: &str = "docs/explore/corpus.jsonl";
pub const IMG_EXPLORE: &str = "docs/img/explore-corpus.png";

/// The frontier table and the Pareto plot of the committed corpus exploration. The grid is
/// not rerun (minutes of model runs and yosys): the result must hold exactly the grid's
/// points (same spec hashes), else this fails with the command that reruns it; a check also
/// compares the plot with the committed file.
fn explore_section(c: &mut Ctx) -> Result<String, String> {
    use shadelsi_explore::{frontier, grid::Grid, plot, store};
    let grid = Grid::load(&c.root.join(EXPLORE_GRID)).map_err(|e| e.to_string())?;
    let mut lines = store::read(&c.root.join(EXPLORE_JSONL))
        .map_err(|e| e.to_string())?
        .lines;
    store::sort(&mut lines);
    let have: Vec<String> = lines.iter().map(|l| l.record.key()).collect();
    let want: Vec<String> = grid.points().iter().map(|p| grid.key(p)).collect();
    if have != want {
        let missing = want.iter().filter(|k| !have.contains(k)).count();
        return Err(format!(
            "{EXPLORE_JSONL} does not hold the points of {EXPLORE_GRID} ({missing} of {} missing or changed); rerun `shadelsi explore {EXPLORE_GRID} --out {EXPLORE_JSONL}`, which runs the missing points (remove the file first when it refuses it: a spec changed)",
            want.len()
        ));
    }
    let recs = store::records(&lines);
    explore_spot_check(&grid, &recs)?;
    let png = plot::png(&recs).map_err(|e| e.to_string())?;
    if c.check && std::fs::read(c.root.join(IMG_EXPLORE)).ok().as_deref() != Some(&png[..]) {
        return Ok(format!(
            "{IMG_EXPLORE} differs from the plot of {EXPLORE_JSONL}\n"
        ));
    }
    c.files.push((IMG_EXPLORE.into(), png));
    Ok(format!(
        "{}\n![Pareto front: pixels per clock against mean error]({})\n\n{}",
        frontier::markdown(&recs),
        IMG_EXPLORE.trim_start_matches("docs/"),
        plot::legend(&recs)
    ))
}

/// Points of the committed exploration measured again (without the area): a code change
/// that moves the figures fails here although the spec hashes stay. The first point of each
/// method on the first scene with the first spec, a fraction of a second each.
fn explore_spot_check(
    grid: &shadelsi_explore::grid::Grid,
    recs: &[shadelsi_explore::point::Record],
) -> Result<(), String> {
    use shadelsi_explore::{area::Area, point, store};
    let no_area = |r: &point::Record| point::Record {
        cells: None,
        flip_flops: None,
        area_note: None,
        ..r.clone()
    };
    let points = grid.points();
    for m in 0..grid.methods.len() {
        let Some(p) = points
            .iter()
            .find(|p| p.spec == 0 && p.scene == 0 && p.method == m)
        else {
            continue;
        };
        let fresh = point::measure(grid, p, &Area::new(false, None));
        // Through the same text and parse as the committed line.
        let fresh: point::Record =
            serde_json::from_str(&store::line(&fresh)).map_err(|e| e.to_string())?;
        if no_area(&fresh) != no_area(&recs[p.index]) {
            return Err(format!(
                "{EXPLORE_JSONL}: point {} ({}, {}, {}) measures differently now; rerun the grid (remove the file, then `shadelsi explore {EXPLORE_GRID} --out {EXPLORE_JSONL}`)",
                p.index, fresh.spec.id, fresh.method, fresh.scene
            ));
        }
    }
    Ok(())
}

fn curve_section(c: &mut Ctx) -> Result<String, String> {
    let t = curve::curve_table(&CURVE_ANGLES);
    c.files.push((
        IMG_CURVE.into(),
        figures::curve_plot(&CURVE_ANGLES, 90.0).map_err(|e| e.to_string())?,
    ));
    Ok(format!(
        "{}\n![error against angle]({})\n",
        t.markdown(),
        IMG_CURVE.trim_start_matches("docs/")
    ))
}

fn figure1_section(c: &mut Ctx) -> Result<String, String> {
    c.files.push((
        IMG_FIGURE1.into(),
        figures::figure1().map_err(|e| e.to_string())?,
    ));
    Ok(format!(
        "![Figure 1: the normal's path at {} degrees]({})\n",
        curve::fmt_angle(figures::FIGURE1_ANGLE_DEG),
        IMG_FIGURE1.trim_start_matches("docs/")
    ))
}

fn scanline_section(c: &mut Ctx) -> Result<String, String> {
    let s = scanline::Scanline::example();
    c.files.push((
        IMG_SCANLINE.into(),
        scanline::line_plot(&s).map_err(|e| e.to_string())?,
    ));
    let v = |n: [f64; 3]| format!("({:.4}, {:.4}, {:.4})", n[0], n[1], n[2]);
    let deg = |p: [f64; 3], q: [f64; 3]| {
        shadelsi_scene::math::dot(p, q)
            .clamp(-1.0, 1.0)
            .acos()
            .to_degrees()
    };
    Ok(format!(
        "n0 = {}, n1 = {}, n2 = {} (n0-n1 {:.1} degrees, n1-n2 {:.1}), a = {} px, b = {} px, \
         L = {}, I = 255 L.n.\n\n{}\n![Figures 2 and 3: intensity and dI/dx along the scanline]({})\n",
        v(s.n[0]),
        v(s.n[1]),
        v(s.n[2]),
        deg(s.n[0], s.n[1]),
        deg(s.n[1], s.n[2]),
        s.a,
        s.b,
        v(s.light),
        scanline::line_markdown(&scanline::line_table(&s)),
        IMG_SCANLINE.trim_start_matches("docs/")
    ))
}

/// The commit the report is generated at: `git rev-parse --short HEAD`, and whether the tree
/// has changes outside the files the report writes.
pub fn commit_line(root: &Path) -> String {
    let git = |args: &[&str]| {
        Command::new("git")
            .args(args)
            .current_dir(root)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let Some(head) = git(&["rev-parse", "--short=12", "HEAD"]) else {
        return "Generated by `shadelsi report` outside a git checkout (no commit).\n".into();
    };
    let dirty = git(&[
        "status",
        "--porcelain",
        "--",
        ".",
        ":!docs/results.md",
        ":!docs/paper.md",
        ":!docs/img",
    ])
    .is_some_and(|s| !s.is_empty());
    format!(
        "Generated by `shadelsi report` at commit `{head}`{}.\n",
        if dirty {
            " plus uncommitted changes"
        } else {
            ""
        }
    )
}

fn run_cli(c: &Ctx, args: &[&str]) -> Result<String, String> {
    let exe = c
        .exe
        .as_ref()
        .ok_or("this section needs the shadelsi binary")?;
    let o = Command::new(exe)
        .args(args)
        .current_dir(&c.root)
        .output()
        .map_err(|e| format!("{}: cannot run: {e}", exe.display()))?;
    if !o.status.success() {
        return Err(format!(
            "`shadelsi {}` failed ({}): {}",
            args.join(" "),
            o.status,
            String::from_utf8_lossy(&o.stderr).trim()
        ));
    }
    String::from_utf8(o.stdout)
        .map_err(|_| format!("`shadelsi {}`: output is not UTF-8", args.join(" ")))
}

fn bench_section(c: &Ctx) -> Result<String, String> {
    let full_args = ["bench", "--json", "--runs", "3", "--no-scenes"];
    let model_args = [
        "bench",
        "--json",
        "--model-only",
        "--runs",
        "5",
        "--triangles",
        "2000",
    ];
    let parse = |args: &[&str]| -> Result<serde_json::Value, String> {
        serde_json::from_str(&run_cli(c, args)?)
            .map_err(|e| format!("`shadelsi {}`: {e}", args.join(" ")))
    };
    // The machine is shared: its load says how far to trust the figures.
    let load = std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|l| l.split_whitespace().next().map(str::to_string));
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    let full = parse(&full_args)?;
    let model = parse(&model_args)?;
    let mut md = ledger::bench_markdown(&full, &model, &full_args.join(" "), &model_args.join(" "));
    if let Some(l) = load {
        md += &format!("\nLoad average (1 min) when the bench started: {l}, on {cores} cores.\n");
    }
    Ok(md)
}

/// Generate one section's content (and queue its files in `c`).
pub fn generate(c: &mut Ctx, s: &Section) -> Result<String, String> {
    match s.source {
        Source::Lib(f) => f(c),
        Source::Cli(args) => {
            let tmp =
                std::env::temp_dir().join(format!("shadelsi-report-{}.png", std::process::id()));
            let tmp = tmp.to_string_lossy().into_owned();
            let mut a: Vec<&str> = args.to_vec();
            if c.check {
                if let Some(k) = a.iter().position(|x| *x == "--out") {
                    if k + 1 < a.len() {
                        a[k + 1] = &tmp;
                    }
                }
            }
            let out = run_cli(c, &a);
            if c.check {
                let _ = std::fs::remove_file(&tmp);
            }
            // The "wrote FILE" line names where the figure went, which a check moves.
            let out: String = out?
                .lines()
                .filter(|l| !l.starts_with("wrote "))
                .map(|l| format!("{l}\n"))
                .collect();
            Ok(format!("```\n{out}```\n"))
        }
        Source::Bench => bench_section(c),
        Source::Timed(f) => f(c),
        Source::Commit => Ok(commit_line(&c.root)),
    }
}

fn markers(name: &str) -> (String, String) {
    (
        format!("<!-- generated:{name} -->\n"),
        format!("<!-- end:{name} -->"),
    )
}

/// The content of block `name` in `text`.
pub fn block<'a>(text: &'a str, name: &str) -> Option<&'a str> {
    let (b, e) = markers(name);
    let i = text.find(&b)? + b.len();
    let j = text[i..].find(&e)? + i;
    Some(&text[i..j])
}

/// `text` with block `name`'s content replaced by `content`.
pub fn splice(text: &str, name: &str, content: &str) -> Result<String, String> {
    let (b, e) = markers(name);
    let i = text
        .find(&b)
        .ok_or_else(|| format!("no marker `{}`", b.trim()))?
        + b.len();
    let j = text[i..]
        .find(&e)
        .ok_or_else(|| format!("no marker `{e}` after `{}`", b.trim()))?
        + i;
    Ok(format!("{}{}{}", &text[..i], content, &text[j..]))
}

/// What a report run does.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// Compare the checked sections with the committed docs instead of writing.
    pub check: bool,
    /// Sections to build (all when empty).
    pub only: Vec<String>,
    /// Leave out the timing sections (bench, waveforms-corpus, trace-instructions).
    pub no_bench: bool,
}

/// The outcome: sections written (or, for a check, found stale), in order.
#[derive(Debug, Clone, Default)]
pub struct Outcome {
    pub built: Vec<String>,
    pub stale: Vec<String>,
    pub files: Vec<String>,
}

/// The one atomic writer of the project (a temporary beside the file, removed on a signal).
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    shadelsi_outfile::write_bytes(path, bytes).map_err(|e| e.0)
}

/// Build (or check) the docs under `root`; `exe` is the `shadelsi` binary for the sections
/// that run a subcommand.
pub fn run(root: &Path, exe: Option<PathBuf>, o: &Options) -> Result<Outcome, String> {
    for n in &o.only {
        if !SECTIONS.iter().any(|s| s.name == n) {
            let mut names: Vec<&str> = SECTIONS.iter().map(|s| s.name).collect();
            names.sort_unstable();
            names.dedup();
            return Err(format!(
                "--only: unknown section `{n}`, expected one of {}",
                names.join(", ")
            ));
        }
    }
    let mut c = Ctx::new(root, exe)?;
    c.check = o.check;
    let mut out = Outcome::default();
    for doc in [RESULTS, PAPER] {
        let path = root.join(doc);
        let orig = std::fs::read_to_string(&path)
            .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
        let mut text = orig.clone();
        for s in SECTIONS.iter().filter(|s| s.doc == doc) {
            let wanted = o.only.is_empty() || o.only.iter().any(|n| n == s.name);
            let skip = (o.check && !s.checked)
                || (o.no_bench && matches!(s.source, Source::Bench | Source::Timed(_)));
            if !wanted || skip {
                continue;
            }
            let content = generate(&mut c, s).map_err(|e| format!("section {}: {e}", s.name))?;
            if o.check {
                match block(&orig, s.name) {
                    Some(old) if old == content => {}
                    _ => out.stale.push(format!("{doc}:{}", s.name)),
                }
            } else {
                text = splice(&text, s.name, &content)
                    .map_err(|e| format!("{}: {e}", path.display()))?;
            }
            out.built.push(format!("{doc}:{}", s.name));
        }
        if text != orig {
            c.files.push((doc.to_string(), text.into_bytes()));
        }
    }
    // Everything is generated before anything is written: a failing section leaves every
    // file as it was.
    if !o.check {
        for (p, bytes) in &c.files {
            write_atomic(&root.join(p), bytes)?;
            out.files.push(p.clone());
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_doc_is_written_through_its_symlink_with_no_temporary_left() {
        // The report's own writer renamed a temporary over the link (and left it on a
        // signal); the shared writer writes through to the link's target.
        let dir = std::env::temp_dir().join(format!("shadelsi-report-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let real = dir.join("real.md");
        let link = dir.join("results.md");
        std::fs::write(&real, "old").unwrap();
        let _ = std::fs::remove_file(&link);
        std::os::unix::fs::symlink(&real, &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        let kept_link = std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink();
        let text = std::fs::read_to_string(&real).unwrap();
        let entries = std::fs::read_dir(&dir).unwrap().count();
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(kept_link, "the link was replaced by a file");
        assert_eq!(text, "new");
        assert_eq!(entries, 2, "a temporary file was left");
    }

    #[test]
    fn splice_replaces_only_the_block() {
        let t = "a\n<!-- generated:x -->\nold\n<!-- end:x -->\nb\n";
        let u = splice(t, "x", "new\n").unwrap();
        assert_eq!(u, "a\n<!-- generated:x -->\nnew\n<!-- end:x -->\nb\n");
        assert_eq!(block(&u, "x"), Some("new\n"));
        assert!(splice(t, "y", "z").unwrap_err().contains("generated:y"));
        assert!(splice("<!-- generated:x -->\n", "x", "z")
            .unwrap_err()
            .contains("end:x"));
    }

    #[test]
    fn section_names_are_unique_per_doc() {
        for (i, a) in SECTIONS.iter().enumerate() {
            for b in &SECTIONS[i + 1..] {
                assert!(
                    a.name != b.name || a.doc != b.doc,
                    "{} twice in {}",
                    a.name,
                    a.doc
                );
            }
        }
    }
}
