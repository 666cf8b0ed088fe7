//! The GTKWave save file's text, and the first span the view is set to.

mod common;

use common::*;
use shadelsi_hw::NoProbe;
use shadelsi_trace::{gtkw_save_file, FirstSpan, GtkwView, VcdTimescale, Window};

#[test]
fn the_first_span_is_the_clocks_the_array_is_active_for_it() {
    let sigs = signals();
    let at = |n: &str| sigs.iter().position(|s| s.name == n).unwrap();
    let rows = record().rows;
    let mut watch = FirstSpan::new(NoProbe, &sigs, 0).unwrap();
    run(&mut watch);
    let span = watch.span().expect("a span ran");
    let active: Vec<u64> = rows.iter().map(|(_, v)| v[at("array.active")]).collect();
    let start = span.start as usize;
    let end = span.end.unwrap() as usize;
    assert_eq!(active[start - 1], 0);
    assert!(active[start..end].iter().all(|&a| a == 1));
    // The first span has 5 pixels: its count runs down from 5, and the second (6) follows.
    assert_eq!(rows[start].1[at("span.count")], 5);
    assert_eq!(
        rows[end].1[at("span.count")],
        6,
        "the view ends where the next span starts"
    );
    // From a later clock: the second span.
    let mut watch = FirstSpan::new(NoProbe, &sigs, end as u64).unwrap();
    run(&mut watch);
    let second = watch.span().unwrap();
    assert_eq!(second.start as usize, end);
    assert_eq!(
        active[second.end.unwrap() as usize],
        0,
        "the array drains after it"
    );
}

#[test]
fn the_save_file_groups_the_signals_by_block() {
    let sigs = signals();
    let sel = Window::all()
        .with_signals(["bus.data", "array.d", "wr.pass"])
        .select(&sigs)
        .unwrap();
    let text = gtkw_save_file(&GtkwView {
        dump: "/x/t.fst",
        signals: &sigs,
        selected: &sel,
        timescale: VcdTimescale::from_period_ns(100).unwrap(),
        clocks: "20..40".parse().unwrap(),
    });
    assert!(
        text.contains("[dumpfile] \"/x/t.fst\"\n[timestart] 2000\n"),
        "{text}"
    );
    let groups: Vec<&str> = text.lines().filter_map(|l| l.strip_prefix('-')).collect();
    assert_eq!(
        groups,
        [
            "bus and FIFO",
            "bus and FIFO",
            "array channel d",
            "array channel d",
            "writer",
            "writer"
        ]
    );
    // Radix: hexadecimal for the bus word, signed decimal for the registers, binary for a bit.
    assert!(text.contains("@22\nchip.bus.data[31:0]\n"), "{text}");
    assert!(
        text.contains("@424\nchip.array.d.f[47:0]\nchip.array.d.d1[47:0]\n"),
        "{text}"
    );
    assert!(text.contains("@28\nchip.wr.pass\n"), "{text}");
    // 20 clocks of 100 ns over GTKWave's 840-pixel pane: 2^-zoom / 200 ns a pixel.
    let zoom: f64 = text
        .lines()
        .find_map(|l| l.strip_prefix('*'))
        .and_then(|l| l.split(' ').next())
        .unwrap()
        .parse()
        .unwrap();
    let ns_per_pixel = 2f64.powf(-zoom) / 200.0;
    assert!((ns_per_pixel * 840.0 - 2000.0).abs() < 1.0, "{zoom}");
}
