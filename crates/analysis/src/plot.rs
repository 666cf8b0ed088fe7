//! A small plotting layer over `plotters`' bitmap backend (built without fonts): panels with a
//! data-to-pixel mapping, grid lines, polylines, markers and digits from a 3x5 pixel font,
//! encoded as PNG.

use plotters::prelude::*;

/// An RGB canvas of `w` x `h` pixels.
pub struct Canvas {
    pub w: u32,
    pub h: u32,
    buf: Vec<u8>,
}

/// A rectangle of the canvas mapping data (x0..x1, y0..y1) to pixels, y up.
#[derive(Debug, Clone, Copy)]
pub struct Panel {
    pub px: (i32, i32, i32, i32),
    pub x: (f64, f64),
    pub y: (f64, f64),
}

impl Panel {
    pub fn map(&self, x: f64, y: f64) -> (i32, i32) {
        let (l, t, r, b) = self.px;
        let fx = (x - self.x.0) / (self.x.1 - self.x.0);
        let fy = (y - self.y.0) / (self.y.1 - self.y.0);
        (
            l + (fx * f64::from(r - l)).round() as i32,
            b - (fy * f64::from(b - t)).round() as i32,
        )
    }
}

/// A plotting failure (the backend's error as text).
#[derive(Debug, Clone, PartialEq)]
pub struct PlotError(pub String);

impl std::fmt::Display for PlotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "plot: {}", self.0)
    }
}
impl std::error::Error for PlotError {}

fn err<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError(format!("{e:?}"))
}

impl Canvas {
    pub fn new(w: u32, h: u32) -> Canvas {
        Canvas {
            w,
            h,
            buf: vec![255; (w * h * 3) as usize],
        }
    }

    fn area(&mut self) -> DrawingArea<BitMapBackend<'_>, plotters::coord::Shift> {
        BitMapBackend::with_buffer(&mut self.buf, (self.w, self.h)).into_drawing_area()
    }

    /// A polyline through data points of `p`.
    pub fn line(
        &mut self,
        p: &Panel,
        pts: &[(f64, f64)],
        c: RGBColor,
        width: u32,
    ) -> Result<(), PlotError> {
        let px: Vec<(i32, i32)> = pts.iter().map(|&(x, y)| p.map(x, y)).collect();
        self.pixel_line(&px, c, width)
    }

    /// A polyline in pixel coordinates.
    pub fn pixel_line(
        &mut self,
        px: &[(i32, i32)],
        c: RGBColor,
        width: u32,
    ) -> Result<(), PlotError> {
        let a = self.area();
        a.draw(&PathElement::new(px.to_vec(), c.stroke_width(width)))
            .map_err(err)?;
        a.present().map_err(err)
    }

    /// A dashed polyline (dashes of `dash` pixels) in data coordinates.
    pub fn dashed(
        &mut self,
        p: &Panel,
        pts: &[(f64, f64)],
        c: RGBColor,
        dash: f64,
    ) -> Result<(), PlotError> {
        for w in pts.windows(2) {
            let (a, b) = (p.map(w[0].0, w[0].1), p.map(w[1].0, w[1].1));
            let len = f64::from((b.0 - a.0).pow(2) + (b.1 - a.1).pow(2)).sqrt();
            let n = (len / dash).ceil().max(1.0) as i32;
            for k in (0..n).step_by(2) {
                let f0 = f64::from(k) / f64::from(n);
                let f1 = (f64::from(k + 1) / f64::from(n)).min(1.0);
                let at = |f: f64| {
                    (
                        a.0 + (f * f64::from(b.0 - a.0)).round() as i32,
                        a.1 + (f * f64::from(b.1 - a.1)).round() as i32,
                    )
                };
                self.pixel_line(&[at(f0), at(f1)], c, 1)?;
            }
        }
        Ok(())
    }

    /// A filled (or hollow) circle marker at a data point.
    pub fn marker(
        &mut self,
        p: &Panel,
        x: f64,
        y: f64,
        c: RGBColor,
        r: i32,
        filled: bool,
    ) -> Result<(), PlotError> {
        let at = p.map(x, y);
        let a = self.area();
        let style = if filled {
            c.filled()
        } else {
            c.stroke_width(2)
        };
        a.draw(&Circle::new(at, r, style)).map_err(err)?;
        a.present().map_err(err)
    }

    /// A filled rectangle in pixel coordinates.
    pub fn rect(
        &mut self,
        x0: i32,
        y0: i32,
        x1: i32,
        y1: i32,
        c: RGBColor,
    ) -> Result<(), PlotError> {
        let a = self.area();
        a.draw(&Rectangle::new([(x0, y0), (x1, y1)], c.filled()))
            .map_err(err)?;
        a.present().map_err(err)
    }

    /// `text` (digits, minus, dot) centred at pixel x, top at y, 3 pixels a font pixel.
    pub fn digits(&mut self, x: i32, y: i32, text: &str) -> Result<(), PlotError> {
        for (px, py) in shadelsi_lab::font::text_pixels(text, x, y, 3) {
            self.rect(px, py, px + 2, py + 2, BLACK)?;
        }
        Ok(())
    }

    /// The panel's frame, horizontal grid lines at `ys` (bold at `bold`) with their labels on
    /// the left, and x ticks at `xs` with labels below.
    pub fn axes(
        &mut self,
        p: &Panel,
        ys: &[(f64, String)],
        bold: Option<f64>,
        xs: &[(f64, String)],
    ) -> Result<(), PlotError> {
        let (l, t, r, b) = p.px;
        let grey = RGBColor(215, 215, 215);
        for (y, label) in ys {
            let is_bold = bold.is_some_and(|v| (v - y).abs() < 1e-12);
            let (_, py) = p.map(p.x.0, *y);
            let c = if is_bold { RGBColor(90, 90, 90) } else { grey };
            self.pixel_line(&[(l, py), (r, py)], c, if is_bold { 2 } else { 1 })?;
            let wpx = label.chars().count() as i32 * 12;
            self.digits(l - 8 - wpx / 2, py - 7, label)?;
        }
        for (x, label) in xs {
            let (px, _) = p.map(*x, p.y.0);
            self.pixel_line(&[(px, b), (px, b + 6)], BLACK, 1)?;
            self.digits(px, b + 10, label)?;
        }
        self.pixel_line(&[(l, t), (l, b), (r, b), (r, t), (l, t)], BLACK, 1)
    }

    /// The image as PNG bytes.
    pub fn png(&self) -> Result<Vec<u8>, PlotError> {
        use image::ImageEncoder;
        let mut out = Vec::new();
        image::codecs::png::PngEncoder::new(&mut out)
            .write_image(&self.buf, self.w, self.h, image::ExtendedColorType::Rgb8)
            .map_err(err)?;
        Ok(out)
    }
}

/// The methods' colours, the same in every figure.
pub mod colour {
    use plotters::style::RGBColor;
    pub const PHONG: RGBColor = RGBColor(0, 0, 0);
    pub const GOURAUD: RGBColor = RGBColor(150, 150, 150);
    pub const TAYLOR: RGBColor = RGBColor(0, 160, 0);
    pub const QUADRATIC: RGBColor = RGBColor(0, 90, 230);
    pub const CUBIC: RGBColor = RGBColor(220, 0, 0);
    pub const FREE: RGBColor = RGBColor(230, 130, 0);
}
