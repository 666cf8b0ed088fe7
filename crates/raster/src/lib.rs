//! Triangle coverage for shadelsi: the spans `(y, x_first, x_last)` of a screen-space triangle
//! under one fill rule (top-left, pixel centres at +0.5, clipped to the image).
//!
//! This one implementation serves the host setup and the float reference renderer, so that a
//! pixel covered by one is covered by the other. It must not depend on any other shadelsi crate.
//!
//! Screen space: x to the right, y downward, in pixels; pixel (i, j) has its centre at
//! (i + 0.5, j + 0.5). A pixel centre is covered when it is strictly inside all three edges, or
//! on an edge that is a top edge (horizontal, interior below) or a left edge (interior to its
//! right). Edges are evaluated in a canonical vertex order, so two triangles sharing an edge
//! evaluate it identically and cover each pixel on it exactly once.

/// One horizontal run of covered pixels: row `y`, columns `x0..=x1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Span {
    pub y: u32,
    pub x0: u32,
    pub x1: u32,
}

impl Span {
    /// Pixels in the span.
    pub fn len(&self) -> u32 {
        self.x1 - self.x0 + 1
    }
    /// Never true: a span has at least one pixel.
    pub fn is_empty(&self) -> bool {
        false
    }
}

/// Why a triangle was not rasterised.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Degenerate {
    /// A coordinate is NaN or infinite.
    NonFinite,
    /// The triangle has zero area.
    ZeroArea,
}

impl std::fmt::Display for Degenerate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Degenerate::NonFinite => "a NaN or infinite coordinate",
            Degenerate::ZeroArea => "zero area",
        })
    }
}

#[derive(Debug, Clone, Copy)]
struct Edge {
    ax: f64,
    ay: f64,
    bx: f64,
    by: f64,
    /// +1 or -1: makes the edge function positive inside the triangle.
    sign: f64,
    top_left: bool,
}

impl Edge {
    fn new(p: [f64; 2], q: [f64; 2], inside: [f64; 2]) -> Edge {
        // Canonical order: the lexicographically smaller vertex first.
        let (a, b) = if (p[0], p[1]) <= (q[0], q[1]) {
            (p, q)
        } else {
            (q, p)
        };
        let mut e = Edge {
            ax: a[0],
            ay: a[1],
            bx: b[0],
            by: b[1],
            sign: 1.0,
            top_left: false,
        };
        if e.raw(inside[0], inside[1]) < 0.0 {
            e.sign = -1.0;
        }
        let nx = e.sign * (e.by - e.ay);
        let ny = -e.sign * (e.bx - e.ax);
        e.top_left = nx > 0.0 || (nx == 0.0 && ny > 0.0);
        e
    }
    #[inline]
    fn raw(&self, x: f64, y: f64) -> f64 {
        (x - self.ax) * (self.by - self.ay) - (y - self.ay) * (self.bx - self.ax)
    }
    #[inline]
    fn covers(&self, x: f64, y: f64) -> bool {
        let e = self.sign * self.raw(x, y);
        e > 0.0 || (e == 0.0 && self.top_left)
    }
}

/// A triangle prepared for coverage queries.
#[derive(Debug, Clone, Copy)]
pub struct Coverage {
    edges: [Edge; 3],
    ymin: f64,
    ymax: f64,
    xmin: f64,
    xmax: f64,
}

impl Coverage {
    /// Prepare a triangle given by its screen positions (x, y).
    pub fn new(v: [[f64; 2]; 3]) -> Result<Coverage, Degenerate> {
        if v.iter().flatten().any(|c| !c.is_finite()) {
            return Err(Degenerate::NonFinite);
        }
        let area =
            (v[1][0] - v[0][0]) * (v[2][1] - v[0][1]) - (v[2][0] - v[0][0]) * (v[1][1] - v[0][1]);
        if area == 0.0 || !area.is_finite() {
            return Err(Degenerate::ZeroArea);
        }
        let edges = [
            Edge::new(v[0], v[1], v[2]),
            Edge::new(v[1], v[2], v[0]),
            Edge::new(v[2], v[0], v[1]),
        ];
        let ys = v.map(|p| p[1]);
        let xs = v.map(|p| p[0]);
        Ok(Coverage {
            edges,
            ymin: ys.iter().cloned().fold(f64::INFINITY, f64::min),
            ymax: ys.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
            xmin: xs.iter().cloned().fold(f64::INFINITY, f64::min),
            xmax: xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        })
    }

    /// Whether the centre of pixel (i, j) is covered (ignoring the image bounds).
    #[inline]
    pub fn covers(&self, i: i64, j: i64) -> bool {
        let (x, y) = (i as f64 + 0.5, j as f64 + 0.5);
        self.edges.iter().all(|e| e.covers(x, y))
    }

    /// The covered columns of row `j`, clipped to `0..width`, or None.
    pub fn row(&self, j: i64, width: u32) -> Option<(u32, u32)> {
        let y = j as f64 + 0.5;
        let mut lo = self.xmin.floor() as i64 - 1;
        let mut hi = self.xmax.ceil() as i64 + 1;
        for e in &self.edges {
            let dy = e.by - e.ay;
            if dy == 0.0 {
                continue;
            }
            let xb = e.ax + (y - e.ay) * (e.bx - e.ax) / dy;
            if !xb.is_finite() {
                continue;
            }
            // Pixel centre i + 0.5 near the boundary.
            let guess = (xb - 0.5).floor() as i64;
            if e.sign * dy > 0.0 {
                lo = lo.max(guess - 1);
            } else {
                hi = hi.min(guess + 2);
            }
        }
        lo = lo.max(0);
        hi = hi.min(i64::from(width) - 1);
        if lo > hi {
            return None;
        }
        // Refine with the exact test: the covered set of a row is one interval.
        let mut a = lo;
        while a <= hi && !self.covers(a, j) {
            a += 1;
        }
        if a > hi {
            return None;
        }
        let mut b = hi;
        while b > a && !self.covers(b, j) {
            b -= 1;
        }
        Some((a as u32, b as u32))
    }

    /// All spans, top to bottom, clipped to a `width` x `height` image.
    pub fn spans(&self, width: u32, height: u32) -> Vec<Span> {
        let mut out = Vec::new();
        self.for_each_span(width, height, |s| out.push(s));
        out
    }

    /// Visit the spans without collecting them.
    pub fn for_each_span(&self, width: u32, height: u32, mut f: impl FnMut(Span)) {
        let j0 = ((self.ymin - 0.5).ceil() as i64).max(0);
        let j1 = ((self.ymax - 0.5).floor() as i64).min(i64::from(height) - 1);
        for j in j0..=j1 {
            if let Some((x0, x1)) = self.row(j, width) {
                f(Span {
                    y: j as u32,
                    x0,
                    x1,
                });
            }
        }
    }
}

/// The spans of a triangle, or why it has none.
pub fn spans(v: [[f64; 2]; 3], width: u32, height: u32) -> Result<Vec<Span>, Degenerate> {
    Ok(Coverage::new(v)?.spans(width, height))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(v: [[f64; 2]; 3], w: u32, h: u32) -> Vec<(u32, u32)> {
        let c = Coverage::new(v).unwrap();
        let mut out = vec![];
        for j in 0..h {
            for i in 0..w {
                if c.covers(i as i64, j as i64) {
                    out.push((i, j));
                }
            }
        }
        out
    }

    fn from_spans(s: &[Span]) -> Vec<(u32, u32)> {
        let mut out = vec![];
        for sp in s {
            for i in sp.x0..=sp.x1 {
                out.push((i, sp.y));
            }
        }
        out.sort_by_key(|&(i, j)| (j, i));
        out
    }

    #[test]
    fn spans_equal_brute_force() {
        let tris = [
            [[4.0, 3.5], [60.0, 10.0], [20.0, 44.0]],
            [[0.0, 0.0], [8.0, 0.0], [0.0, 8.0]],
            [[-5.0, -3.0], [70.0, 20.0], [10.0, 60.0]],
            [[1.5, 1.5], [1.5, 9.5], [9.5, 1.5]],
        ];
        for t in tris {
            assert_eq!(
                from_spans(&spans(t, 64, 48).unwrap()),
                brute(t, 64, 48),
                "{t:?}"
            );
        }
    }

    #[test]
    fn top_left_rule_on_a_square_split_in_two() {
        // Square [0,8]x[0,8] split along the diagonal: every pixel covered exactly once, the
        // top (y = 0) and left (x = 0) edges are in, and pixel centres are never on the outer
        // edges, so 64 pixels.
        let a = [[0.0, 0.0], [8.0, 0.0], [8.0, 8.0]];
        let b = [[0.0, 0.0], [8.0, 8.0], [0.0, 8.0]];
        let mut all = from_spans(&spans(a, 16, 16).unwrap());
        all.extend(from_spans(&spans(b, 16, 16).unwrap()));
        all.sort();
        let n = all.len();
        all.dedup();
        assert_eq!(n, all.len(), "a pixel covered twice");
        assert_eq!(n, 64);
        // Edges through pixel centres: top edge at y = 0.5 is in, bottom edge at y = 2.5 out;
        // left edge at x = 0.5 in, right edge at x = 2.5 out.
        let sq1 = [[0.5, 0.5], [2.5, 0.5], [2.5, 2.5]];
        let sq2 = [[0.5, 0.5], [2.5, 2.5], [0.5, 2.5]];
        let mut px = from_spans(&spans(sq1, 8, 8).unwrap());
        px.extend(from_spans(&spans(sq2, 8, 8).unwrap()));
        px.sort();
        assert_eq!(px, vec![(0, 0), (0, 1), (1, 0), (1, 1)]);
    }

    #[test]
    fn degenerate() {
        assert_eq!(
            spans([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]], 8, 8).unwrap_err(),
            Degenerate::ZeroArea
        );
        assert_eq!(
            spans([[0.0, f64::NAN], [1.0, 1.0], [2.0, 0.0]], 8, 8).unwrap_err(),
            Degenerate::NonFinite
        );
    }

    proptest::proptest! {
        #[test]
        fn shared_edges_no_gaps_no_overlaps(
            pts in proptest::collection::vec((-4.0f64..36.0, -4.0f64..36.0), 4)
        ) {
            // Two triangles sharing the edge p1-p2, on opposite sides of it.
            let p: Vec<[f64; 2]> = pts.iter().map(|&(x, y)| [x, y]).collect();
            let side = |q: [f64; 2]| (p[2][0] - p[1][0]) * (q[1] - p[1][1]) - (p[2][1] - p[1][1]) * (q[0] - p[1][0]);
            proptest::prop_assume!(side(p[0]) * side(p[3]) < 0.0);
            let t1 = [p[0], p[1], p[2]];
            let t2 = [p[3], p[2], p[1]];
            let (Ok(c1), Ok(c2)) = (Coverage::new(t1), Coverage::new(t2)) else { return Ok(()); };
            let a = from_spans(&c1.spans(32, 32));
            let b = from_spans(&c2.spans(32, 32));
            proptest::prop_assert_eq!(&a, &brute(t1, 32, 32));
            proptest::prop_assert_eq!(&b, &brute(t2, 32, 32));
            for q in &a { proptest::prop_assert!(!b.contains(q), "pixel {:?} covered twice", q); }
        }
    }
}
