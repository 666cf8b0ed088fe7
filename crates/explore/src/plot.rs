//! The Pareto plot (PNG; no text but digits: the plotting crate is built without fonts). One
//! panel per scene, two panels a row. In each, x is pixels per clock (0 to 1, a tick every
//! 0.1, digits at 0, .5 and 1), y is log2 of the mean error against exact Phong in LSB (a
//! grid line and its digits per power of two, the bold line at 0 = 1 LSB); a point is a
//! marker coloured by method ([`COLOURS`], in the order the methods first appear), shaped by
//! base spec (circle, square, diamond, then again), sized by its yosys cells (radius 3 px for
//! the smallest area of the plot to 10 px for the largest, linear in cells between; hollow
//! when its area is unknown); the
//! frontier is the black line. Invalid and failed points are not drawn.

use crate::frontier::{frontier, scenes};
use crate::point::Record;
use crate::ExploreError;
use plotters::prelude::*;

/// The marker colours with their names (the legend under the plot names them).
pub const COLOURS: [(&str, RGBColor); 8] = [
    ("red", RGBColor(220, 40, 40)),
    ("blue", RGBColor(40, 90, 220)),
    ("green", RGBColor(30, 160, 60)),
    ("orange", RGBColor(240, 140, 0)),
    ("purple", RGBColor(150, 60, 190)),
    ("teal", RGBColor(0, 160, 170)),
    ("brown", RGBColor(140, 90, 40)),
    ("grey", RGBColor(120, 120, 120)),
];
/// The marker shapes by base spec, in order.
pub const SHAPES: [&str; 3] = ["circle", "square", "diamond"];

const PANEL_W: i32 = 480;
const PANEL_H: i32 = 360;
/// Below this mean error (LSB) a point is drawn at it.
const FLOOR_LOG2: f64 = -10.0;

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

fn err<E: std::fmt::Debug>(e: E) -> ExploreError {
    ExploreError::Plot(format!("{e:?}"))
}

/// `text` in 2x-scaled glyphs centred on x, top at y.
fn digits(a: &Area, x: i32, y: i32, text: &str) -> Result<(), ExploreError> {
    for (px, py) in shadelsi_lab::font::text_pixels(text, x, y, 2) {
        a.draw(&Rectangle::new(
            [(px, py), (px + 2, py + 2)],
            BLACK.filled(),
        ))
        .map_err(err)?;
    }
    Ok(())
}

/// The order of first appearance of `key` over the records.
fn order(records: &[Record], key: impl Fn(&Record) -> &str) -> Vec<String> {
    let mut v: Vec<String> = Vec::new();
    for r in records {
        if !v.iter().any(|x| x == key(r)) {
            v.push(key(r).to_string());
        }
    }
    v
}

/// The legend of [`png`]: which colour is which method, which shape which base spec.
pub fn legend(records: &[Record]) -> String {
    let methods = order(records, |r| &r.method);
    let bases = order(records, |r| &r.spec.base);
    let m: Vec<String> = methods
        .iter()
        .enumerate()
        .map(|(i, m)| format!("{m} {}", COLOURS[i % COLOURS.len()].0))
        .collect();
    let b: Vec<String> = bases
        .iter()
        .enumerate()
        .map(|(i, b)| format!("{b} {}", SHAPES[i % SHAPES.len()]))
        .collect();
    let cells: Vec<u64> = records
        .iter()
        .filter(|r| r.is_ok())
        .filter_map(|r| r.cells)
        .collect();
    let size = match (cells.iter().min(), cells.iter().max()) {
        (Some(lo), Some(hi)) => {
            format!("yosys cells, radius 3 px at {lo} to 10 px at {hi} (hollow: not measured)")
        }
        _ => "no area measured (hollow)".into(),
    };
    format!(
        "Panels: {} (left to right, top to bottom). x: pixels per clock, 0 to 1; y: log2 of the mean error against exact Phong (LSB; bold line: 1 LSB). Colours: {}. Shapes: {}. Marker size: {size}. Black line: the frontier.\n",
        scenes(records).join(", "),
        m.join(", "),
        b.join(", ")
    )
}

/// The y range: log2 of the mean errors, floored and ceiled, at least [-1, 1].
fn y_range(points: &[&Record]) -> (f64, f64) {
    let ys = points.iter().filter_map(|r| r.error_mean).map(log2_err);
    let (lo, hi) = ys.fold((-1.0f64, 1.0f64), |(l, h), y| (l.min(y), h.max(y)));
    (lo.floor(), hi.ceil())
}

fn log2_err(e: f64) -> f64 {
    if e > 0.0 {
        e.log2().max(FLOOR_LOG2)
    } else {
        FLOOR_LOG2
    }
}

/// The plot of `records` as PNG bytes.
pub fn png(records: &[Record]) -> Result<Vec<u8>, ExploreError> {
    let sc = scenes(records);
    let cols = sc.len().clamp(1, 2) as i32;
    let rows = (sc.len().max(1) as i32 + cols - 1) / cols;
    let (w, h) = ((PANEL_W * cols) as u32, (PANEL_H * rows) as u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    let on = frontier(records);
    let ok: Vec<&Record> = records.iter().filter(|r| r.is_ok()).collect();
    let (y0, y1) = y_range(&ok);
    let xmax = ok
        .iter()
        .filter_map(|r| r.pixels_per_clock)
        .fold(1.0f64, f64::max)
        .ceil();
    let cells = ok.iter().filter_map(|r| r.cells);
    let (min_cells, max_cells) = (cells.clone().min().unwrap_or(0), cells.max().unwrap_or(0));
    let methods = order(records, |r| &r.method);
    let bases = order(records, |r| &r.spec.base);
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        for (si, scene) in sc.iter().enumerate() {
            let (ox, oy) = ((si as i32 % cols) * PANEL_W, (si as i32 / cols) * PANEL_H);
            let (l, t, r, b) = (ox + 44, oy + 16, ox + PANEL_W - 16, oy + PANEL_H - 36);
            let map = |x: f64, y: f64| {
                (
                    l + (x / xmax * f64::from(r - l)).round() as i32,
                    b - ((y - y0) / (y1 - y0) * f64::from(b - t)).round() as i32,
                )
            };
            frame(&root, (l, t, r, b), (y0, y1), xmax, &map)?;
            let mut front: Vec<(f64, f64)> = Vec::new();
            for (rec, &f) in records.iter().zip(&on) {
                let (Some(x), Some(e)) = (rec.pixels_per_clock, rec.error_mean) else {
                    continue;
                };
                if rec.scene != *scene || !rec.is_ok() {
                    continue;
                }
                let y = log2_err(e);
                if f {
                    front.push((x, y));
                }
                let mi = methods.iter().position(|m| *m == rec.method).unwrap_or(0);
                let bi = bases.iter().position(|m| *m == rec.spec.base).unwrap_or(0);
                let size = rec.cells.map(|c| {
                    let span = (max_cells - min_cells).max(1) as f64;
                    3 + (7.0 * (c - min_cells) as f64 / span).round() as i32
                });
                marker(
                    &root,
                    map(x, y),
                    COLOURS[mi % COLOURS.len()].1,
                    bi % SHAPES.len(),
                    size,
                )?;
            }
            front.sort_by(|a, b| a.0.total_cmp(&b.0));
            let pts: Vec<(i32, i32)> = front.iter().map(|&(x, y)| map(x, y)).collect();
            root.draw(&PathElement::new(pts, BLACK.stroke_width(1)))
                .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    encode(w, h, &buf)
}

/// Grid, axes, ticks and digits of one panel.
fn frame(
    root: &Area,
    (l, t, r, b): (i32, i32, i32, i32),
    (y0, y1): (f64, f64),
    xmax: f64,
    map: &dyn Fn(f64, f64) -> (i32, i32),
) -> Result<(), ExploreError> {
    let grey = RGBColor(215, 215, 215);
    let mut y = y0;
    while y <= y1 + 1e-9 {
        let (_, py) = map(0.0, y);
        let style = if y == 0.0 {
            BLACK.stroke_width(2)
        } else {
            grey.stroke_width(1)
        };
        root.draw(&PathElement::new(vec![(l, py), (r, py)], style))
            .map_err(err)?;
        digits(root, l - 20, py - 5, &format!("{}", y as i64))?;
        y += 1.0;
    }
    let steps = (xmax * 10.0).round() as i32;
    for k in 0..=steps {
        let x = f64::from(k) / 10.0;
        let (px, _) = map(x, y0);
        let len = if k % 5 == 0 { 8 } else { 4 };
        root.draw(&PathElement::new(
            vec![(px, b), (px, b + len)],
            BLACK.stroke_width(1),
        ))
        .map_err(err)?;
        if k % 5 == 0 {
            let label = if k % 10 == 0 {
                format!("{}", k / 10)
            } else {
                format!("{x}").trim_start_matches('0').to_string()
            };
            digits(root, px, b + 12, &label)?;
        }
    }
    root.draw(&PathElement::new(
        vec![(l, t), (l, b), (r, b)],
        BLACK.stroke_width(1),
    ))
    .map_err(err)
}

/// A marker at `p`: `shape` by base spec, radius `size` (hollow radius 3 when None).
fn marker(
    root: &Area,
    p: (i32, i32),
    c: RGBColor,
    shape: usize,
    size: Option<i32>,
) -> Result<(), ExploreError> {
    let rad = size.unwrap_or(3);
    let style = if size.is_some() {
        c.filled()
    } else {
        c.stroke_width(1)
    };
    let (x, y) = p;
    match shape {
        0 => root.draw(&Circle::new(p, rad, style)).map_err(err),
        1 => root
            .draw(&Rectangle::new(
                [(x - rad, y - rad), (x + rad, y + rad)],
                style,
            ))
            .map_err(err),
        _ => root
            .draw(&Polygon::new(
                vec![(x, y - rad), (x + rad, y), (x, y + rad), (x - rad, y)],
                style,
            ))
            .map_err(err),
    }
}

fn encode(w: u32, h: u32, rgb: &[u8]) -> Result<Vec<u8>, ExploreError> {
    use image::ImageEncoder;
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(rgb, w, h, image::ExtendedColorType::Rgb8)
        .map_err(err)?;
    Ok(out)
}
