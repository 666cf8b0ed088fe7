//! Forward differencing (method.md section 7): in f64 it reproduces the polynomial; with the
//! quantised start values of the hw-spec it stays within the bound that hw-spec/README.md
//! ("Register widths: the derivation") states.

mod common;

use common::{halfway, material, Rng, FS};
use shadelsi_setup::{channels, quantized_differences, Method, Poly2, TriInput};
use shadelsi_spec::{RegId, Spec};

/// C(n, k) as f64.
fn binom(n: u64, k: u64) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n as f64 - i as f64) / (i + 1) as f64)
}

/// A random cubic about `origin` whose terms are at most `scale` over a `len`-pixel square
/// (so its values there are O(scale), as a channel's are over its triangle).
fn random_poly(rng: &mut Rng, origin: [f64; 2], len: f64, scale: f64) -> Poly2 {
    let mut p = Poly2::zero(origin);
    for i in 0..4 {
        for j in 0..4 - i {
            p.c[i][j] = rng.range(-1.0, 1.0) * scale / len.powi((i + j) as i32);
        }
    }
    p
}

/// sum |c_ij| |dx|^i |dy|^j: the size of the terms at (x, y), the scale of f64 rounding.
fn magnitude(p: &Poly2, x: f64, y: f64) -> f64 {
    let (dx, dy) = ((x - p.origin[0]).abs(), (y - p.origin[1]).abs());
    let mut m = 0.0;
    for i in 0..4 {
        for j in 0..4 - i {
            m += p.c[i][j].abs() * dx.powi(i as i32) * dy.powi(j as i32);
        }
    }
    m
}

#[test]
fn forward_differences_in_f64_reproduce_random_polynomials() {
    // Tolerance: 1e-10 of the size of the polynomial's terms over the span. Stepping n pixels
    // adds n roundings of the running value (n eps ~ 5e-13 for n = 2048) and the start values'
    // own rounding grows like C(n, k) eps |D_k|, of the same order; 1e-10 leaves a wide margin.
    let rel = 1e-10;
    let mut rng = Rng::new(10);
    for case in 0..300 {
        let len = rng.int(1, 2048);
        let origin = [rng.range(0.0, 2048.0), rng.range(0.0, 2048.0)];
        let scale = [1.0, 255.0, 1e-3][case % 3];
        let p = random_poly(&mut rng, origin, len as f64, scale);
        let y = (origin[1] + rng.range(-(len as f64), len as f64)).floor() + 0.5;
        let x0 = (origin[0] + rng.range(-(len as f64), 0.0)).floor();
        let mut d = p.span_differences(y, x0 + 0.5);
        let span_mag = (0..=len)
            .map(|k| magnitude(&p, x0 + 0.5 + k as f64, y))
            .fold(0.0, f64::max);
        for k in 0..len {
            let x = x0 + 0.5 + k as f64;
            let want = p.eval(x, y);
            assert!(
                (d[0] - want).abs() <= rel * span_mag,
                "case {case} (span {len}), pixel {k}: stepped {} != {want} (terms {span_mag})",
                d[0]
            );
            d = [d[0] + d[1], d[1] + d[2], d[2] + d[3], d[3]];
        }
    }
}

#[test]
fn quantisation_error_stays_within_the_hw_spec_bound() {
    let spec = Spec::builtin();
    let mut rng = Rng::new(11);
    let light = rng.unit_near([0.0, 0.0, 1.0], 0.8);
    let h = halfway(light);
    let m = material(0.5);
    let max_span = spec.frame.max_span;
    // Precision of each register's load, per channel: the load LSB is 2^-(carried.frac).
    let prec =
        |chan: u8| [0u8, 1, 2, 3].map(|idx| spec.load_of(RegId { chan, idx }).carried.frac as i32);
    let bound = |chan: u8, n: u64| -> f64 {
        let p = prec(chan);
        (0..4)
            .map(|k| binom(n, k as u64) * 0.5 * (2f64).powi(-p[k]))
            .sum()
    };
    // The hw-spec README's numbers for the worst case n = max_span (2048): 0.0112 LSB for d,
    // 9.9e-7 for s (56-bit s channel); the test uses the same expression per pixel.
    assert!(
        (bound(0, 2048) - 0.0112).abs() < 0.0005,
        "{}",
        bound(0, 2048)
    );
    assert!(
        (bound(1, 2048) - 9.94e-7).abs() < 0.05e-7,
        "{}",
        bound(1, 2048)
    );
    let mut worst = [0.0f64; 2]; // largest |error| / bound seen, per channel
    let mut spans = 0;
    for case in 0..200 {
        let method = [
            Method::KaiCubic,
            Method::KaiQuad,
            Method::Bishop,
            Method::Gouraud,
        ][case % 4];
        // Wide triangles too, so spans reach max_span (and are split as setup splits them).
        let p = if case % 8 < 2 {
            let mut p = rng.triangle(4000.0, 200.0);
            for v in &mut p {
                v[0] = v[0].min(4095.0);
            }
            p
        } else {
            rng.any_triangle()
        };
        let n = rng.normals(0.7);
        let input = TriInput {
            p,
            n,
            material: &m,
            light,
            halfway: h,
            full_scale: FS,
        };
        let ch = channels(&input, method, [None; 3]).expect("channels");
        let spans_of = shadelsi_raster::spans(p.map(|v| [v[0], v[1]]), 4096, 4096).expect("spans");
        for (si, sp) in spans_of.iter().enumerate() {
            // A sample of the rows of the big triangles, every row of the small ones.
            if spans_of.len() > 24 && si % (spans_of.len() / 12) != 0 {
                continue;
            }
            let mut x = sp.x0;
            while x <= sp.x1 {
                let last = (x + max_span - 1).min(sp.x1);
                spans += 1;
                for (chan, poly) in [(0u8, Some(&ch.d)), (1, ch.s.as_ref())] {
                    let Some(poly) = poly else { continue };
                    let fx = spec.channel(chan);
                    let lsb = fx.lsb();
                    let q = quantized_differences(&spec, chan, poly, sp.y, x);
                    let mut r = q.map(i128::from);
                    let yc = f64::from(sp.y) + 0.5;
                    for k in 0..=(last - x) {
                        let xc = f64::from(x + k) + 0.5;
                        let exact = poly.eval(xc, yc);
                        let got = r[0] as f64 * lsb;
                        let err = (got - exact).abs();
                        // f64 slack: the rounding of the start values' f64 computation and of
                        // the evaluation, far below the bound.
                        let slack = 1e-12 * (1.0 + exact.abs()) + 1e-9 * bound(chan, 1);
                        let b = bound(chan, u64::from(k));
                        assert!(
                            err <= b + slack,
                            "case {case} {method} chan {chan}: span y={} x={x}, pixel {k}: \
                             |{got} - {exact}| = {err} > bound {b}",
                            sp.y
                        );
                        worst[chan as usize] = worst[chan as usize].max(err / (b + slack));
                        r = [r[0] + r[1], r[1] + r[2], r[2] + r[3], r[3]];
                    }
                }
                x = last + 1;
            }
        }
    }
    assert!(spans > 1000, "only {spans} spans tested");
    eprintln!(
        "largest error / bound: d {:.3}, s {:.3}",
        worst[0], worst[1]
    );
}
