//! The sweep's plot (RGB pixels; no text: the plotting crate is built without fonts). Two
//! panels share the x axis, F from the first to the last swept value with a tick per bit
//! (taller every 4 bits, counted from the first): left, log2 of the largest error over the
//! regression scenes (grid line per power of two, bold line at log2 = 0, i.e. 1 LSB, the
//! bound; a 0 error is drawn at the bottom, -1); right, log2 of the break length (grid 4 = 16
//! to 11 = 2048; "none up to 2048" drawn as a hollow marker at 12). Digits under the ticks
//! are drawn with a small built-in pixel font.

use crate::sweep::Row;
use crate::LabError;
use plotters::prelude::*;

/// Plot width in pixels.
pub const PLOT_W: u32 = 960;
/// Plot height in pixels.
pub const PLOT_H: u32 = 420;

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

fn err<E: std::fmt::Debug>(e: E) -> LabError {
    LabError::Plot(format!("{e:?}"))
}

/// `v` in pixel digits centred on x, top at y.
fn draw_digits(root: &Area, x: i32, y: i32, v: i64) -> Result<(), LabError> {
    for (px, py) in crate::font::text_pixels(&v.to_string(), x, y, 2) {
        root.draw(&Rectangle::new(
            [(px, py), (px + 2, py + 2)],
            BLACK.filled(),
        ))
        .map_err(err)?;
    }
    Ok(())
}

/// One panel's frame: x from `x0` to `x1` px, y values `y0..=y1` over the plot's height,
/// a bold grid line at `mark`.
struct Panel {
    x0: i32,
    x1: i32,
    y0: f64,
    y1: f64,
    mark: f64,
}

const TOP: i32 = 20;
const BOTTOM: i32 = PLOT_H as i32 - 40;

impl Panel {
    fn sx(&self, f: f64, fa: f64, fb: f64) -> i32 {
        self.x0 + ((f - fa) / (fb - fa) * f64::from(self.x1 - self.x0)).round() as i32
    }
    fn sy(&self, v: f64) -> i32 {
        BOTTOM - ((v - self.y0) / (self.y1 - self.y0) * f64::from(BOTTOM - TOP)).round() as i32
    }
    /// Grid, axes, x ticks and their digits.
    fn frame(&self, root: &Area, fr: &[u32], fa: f64, fb: f64) -> Result<(), LabError> {
        let grey = RGBColor(210, 210, 210);
        let mut yv = self.y0;
        while yv <= self.y1 + 1e-9 {
            let bold = (yv - self.mark).abs() < 1e-9;
            let (c, w) = if bold { (BLACK, 2) } else { (grey, 1) };
            let y = self.sy(yv);
            root.draw(&PathElement::new(
                vec![(self.x0, y), (self.x1, y)],
                c.stroke_width(w),
            ))
            .map_err(err)?;
            draw_digits(root, self.x0 - 14, y - 5, yv as i64)?;
            yv += 1.0;
        }
        root.draw(&PathElement::new(
            vec![(self.x0, TOP), (self.x0, BOTTOM), (self.x1, BOTTOM)],
            BLACK.stroke_width(1),
        ))
        .map_err(err)?;
        for (k, &f) in fr.iter().enumerate() {
            let x = self.sx(f as f64, fa, fb);
            let len = if k % 4 == 0 { 8 } else { 4 };
            root.draw(&PathElement::new(
                vec![(x, BOTTOM), (x, BOTTOM + len)],
                BLACK.stroke_width(1),
            ))
            .map_err(err)?;
            if k % 4 == 0 {
                draw_digits(root, x, BOTTOM + 12, i64::from(f))?;
            }
        }
        Ok(())
    }
}

/// The plot of a sweep's rows, as `PLOT_W x PLOT_H` RGB bytes.
pub fn plot(rows: &[Row]) -> Result<Vec<u8>, LabError> {
    let mut buf = vec![255u8; (PLOT_W * PLOT_H * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (PLOT_W, PLOT_H)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let fr: Vec<u32> = rows.iter().map(|r| r.frac).collect();
        let fa = *fr.first().unwrap_or(&0) as f64;
        let fb = *fr.last().unwrap_or(&1) as f64;
        let fb = if fb > fa { fb } else { fa + 1.0 };
        let errs: Vec<(f64, f64)> = rows
            .iter()
            .filter_map(|r| {
                r.max_abs
                    .map(|m| (r.frac as f64, if m == 0 { -1.0 } else { (m as f64).log2() }))
            })
            .collect();
        let ymax_err = errs.iter().map(|p| p.1).fold(1.0f64, f64::max).ceil();
        let brk: Vec<(f64, f64, bool)> = rows
            .iter()
            .filter(|r| r.invalid.is_none())
            .map(|r| {
                let v = r.break_len.map_or(12.0, |l| (l as f64).log2());
                (r.frac as f64, v, r.break_len.is_none())
            })
            .collect();
        let left = Panel {
            x0: 40,
            x1: 470,
            y0: -1.0,
            y1: ymax_err,
            mark: 0.0,
        };
        let right = Panel {
            x0: 520,
            x1: 950,
            y0: 4.0,
            y1: 12.0,
            mark: 11.0,
        };
        left.frame(&root, &fr, fa, fb)?;
        let pts: Vec<(i32, i32)> = errs
            .iter()
            .map(|&(f, v)| (left.sx(f, fa, fb), left.sy(v)))
            .collect();
        root.draw(&PathElement::new(pts.clone(), RED.stroke_width(2)))
            .map_err(err)?;
        for p in pts {
            root.draw(&Circle::new(p, 4, RED.filled())).map_err(err)?;
        }
        right.frame(&root, &fr, fa, fb)?;
        let pts: Vec<(i32, i32)> = brk
            .iter()
            .map(|&(f, v, _)| (right.sx(f, fa, fb), right.sy(v)))
            .collect();
        root.draw(&PathElement::new(pts, BLUE.stroke_width(2)))
            .map_err(err)?;
        for &(f, v, none) in &brk {
            let style = if none {
                BLUE.stroke_width(2)
            } else {
                BLUE.filled()
            };
            root.draw(&Circle::new((right.sx(f, fa, fb), right.sy(v)), 4, style))
                .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    Ok(buf)
}
