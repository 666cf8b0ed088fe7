//! The one-dimensional figures: the error against angle (log scale) and the paper's Figure 1,
//! the normal's path in normal space. PNG, no text but digits (the plotting crate has no fonts);
//! the colours are those of [`crate::plot::colour`] and are named in the docs' captions.

use crate::curve::{curve_table, CurveMethod, Span};
use crate::plot::{colour, Canvas, Panel, PlotError};
use plotters::style::RGBColor;
use shadelsi_scene::math::V3;

/// The angle of Figure 1, degrees: wide enough that the methods' paths separate visibly.
pub const FIGURE1_ANGLE_DEG: f64 = 90.0;

fn method_colour(m: CurveMethod) -> RGBColor {
    match m {
        CurveMethod::Gouraud => colour::GOURAUD,
        CurveMethod::Taylor => colour::TAYLOR,
        CurveMethod::Quadratic => colour::QUADRATIC,
        CurveMethod::Cubic => colour::CUBIC,
    }
}

/// Error against angle: log10 of each method's largest |n - n_hat| (LSB) from 1 to
/// `max_angle` degrees (lines), with markers at `marked` angles; grid per decade, bold at 1 LSB.
pub fn curve_plot(marked: &[f64], max_angle: f64) -> Result<Vec<u8>, PlotError> {
    let mut cv = Canvas::new(900, 560);
    let (y0, y1) = (-3.0, 2.0);
    let p = Panel {
        px: (70, 20, 870, 510),
        x: (0.0, max_angle),
        y: (y0, y1),
    };
    let ys: Vec<(f64, String)> = (-3..=2).map(|k| (f64::from(k), k.to_string())).collect();
    let step = if max_angle > 100.0 { 20 } else { 10 };
    let xs: Vec<(f64, String)> = (0..=(max_angle as i32))
        .step_by(step)
        .map(|a| (f64::from(a), a.to_string()))
        .collect();
    cv.axes(&p, &ys, Some(0.0), &xs)?;
    let dense: Vec<f64> = (1..=(max_angle as i32)).map(f64::from).collect();
    let td = curve_table(&dense);
    let tm = curve_table(marked);
    let clip = |v: f64| v.max(1e-300).log10().clamp(y0, y1);
    for (k, m) in CurveMethod::ALL.into_iter().enumerate() {
        let pts: Vec<(f64, f64)> = dense
            .iter()
            .zip(&td.value[k])
            .map(|(&a, &e)| (a, clip(e)))
            .collect();
        cv.line(&p, &pts, method_colour(m), 2)?;
        for (&a, &e) in marked.iter().zip(&tm.value[k]) {
            cv.marker(&p, a, clip(e), method_colour(m), 4, true)?;
        }
    }
    cv.png()
}

/// Coordinates of a normal in the plane of n0 and n1 (n0 along x).
fn in_plane(v: V3) -> (f64, f64) {
    (v[0], v[1])
}

/// Figure 1: the normal's path from n0 to n1 (`FIGURE1_ANGLE_DEG` apart) in their plane:
/// exact Phong (the unit circle's arc, black; the rest of the circle light grey), Gouraud (the
/// chord, grey), Bishop's Taylor (green), the quadratic (blue, control polygon dashed) and
/// the cubic (red, control polygon dashed, control points as rings). Each curve's point at
/// t = 1/2 is a dot.
pub fn figure1() -> Result<Vec<u8>, PlotError> {
    let s = Span::at_angle(FIGURE1_ANGLE_DEG);
    let mut cv = Canvas::new(720, 720);
    let p = Panel {
        px: (60, 20, 700, 660),
        x: (-0.4, 1.15),
        y: (-0.4, 1.15),
    };
    let ticks: Vec<(f64, String)> = [0.0, 0.5, 1.0]
        .iter()
        .map(|&v| (v, format!("{v}")))
        .collect();
    cv.axes(&p, &ticks, None, &ticks)?;
    let circle: Vec<(f64, f64)> = (0..=200)
        .map(|i| {
            let a = std::f64::consts::FRAC_PI_2 * f64::from(i) / 200.0 * 1.1 - 0.08;
            (a.cos(), a.sin())
        })
        .collect();
    cv.line(&p, &circle, RGBColor(225, 225, 225), 1)?;
    let ts: Vec<f64> = (0..=200).map(|i| f64::from(i) / 200.0).collect();
    let path =
        |f: &dyn Fn(f64) -> V3| -> Vec<(f64, f64)> { ts.iter().map(|&t| in_plane(f(t))).collect() };
    let cp = s.cubic_points().map(in_plane);
    let qp = s.quadratic_points().map(in_plane);
    cv.dashed(&p, &cp, colour::CUBIC, 6.0)?;
    cv.dashed(&p, &qp, colour::QUADRATIC, 6.0)?;
    for &(x, y) in &cp[1..3] {
        cv.marker(&p, x, y, colour::CUBIC, 6, false)?;
    }
    cv.marker(&p, qp[1].0, qp[1].1, colour::QUADRATIC, 6, false)?;
    cv.line(&p, &path(&|t| s.phong(t)), colour::PHONG, 3)?;
    for m in CurveMethod::ALL {
        cv.line(&p, &path(&|t| s.eval(m, t)), method_colour(m), 2)?;
    }
    let (hx, hy) = in_plane(s.phong(0.5));
    cv.marker(&p, hx, hy, colour::PHONG, 4, true)?;
    for m in CurveMethod::ALL {
        let (x, y) = in_plane(s.eval(m, 0.5));
        cv.marker(&p, x, y, method_colour(m), 4, true)?;
    }
    for &(x, y) in &[cp[0], cp[3]] {
        cv.marker(&p, x, y, colour::PHONG, 5, true)?;
    }
    cv.png()
}
