//! The control points of the seed's Bezier triangles (method.md sections 4 to 6): the
//! formulas, exactness of value and first derivative at both ends of every edge, and the
//! product form, both for the normal field and for the screen-space channel polynomials.

mod common;

use common::{halfway, material, max_abs_diff, point, Rng, FS};
use shadelsi_scene::math::V3;
use shadelsi_setup::methods::{cubic_points, eval_cubic, quad_points};
use shadelsi_setup::{channels, Method, TriInput};

fn d3(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
/// `x a + y b + z c`, componentwise.
fn comb(x: f64, a: V3, y: f64, b: V3, z: f64, c: V3) -> V3 {
    [0, 1, 2].map(|i| x * a[i] + y * b[i] + z * c[i])
}

#[test]
fn control_points_match_the_formulas() {
    let mut rng = Rng::new(1);
    for case in 0..2000 {
        // Any unit normals, and realistic ones (a mesh's neighbours).
        let n = if case % 2 == 0 {
            [rng.unit(), rng.unit(), rng.unit()]
        } else {
            rng.normals(0.6)
        };
        let (c01, c12, c20) = (d3(n[0], n[1]), d3(n[1], n[2]), d3(n[2], n[0]));
        let (a01, a12, a20) = (1.0 - c01, 1.0 - c12, 1.0 - c20);
        // b_near = n_a + (n_b - c_ab n_a) / 3
        let edge = |a: V3, b: V3, c: f64| comb(1.0 - c / 3.0, a, 1.0 / 3.0, b, 0.0, b);
        let want = [
            n[0],
            n[1],
            n[2],
            edge(n[0], n[1], c01), // b210
            edge(n[1], n[0], c01), // b120
            edge(n[1], n[2], c12), // b021
            edge(n[2], n[1], c12), // b012
            edge(n[2], n[0], c20), // b102
            edge(n[0], n[2], c20), // b201
            // b111 = ((2 + A12) n0 + (2 + A20) n1 + (2 + A01) n2) / 6
            comb(
                (2.0 + a12) / 6.0,
                n[0],
                (2.0 + a20) / 6.0,
                n[1],
                (2.0 + a01) / 6.0,
                n[2],
            ),
        ];
        let got = cubic_points(&n);
        for (k, (g, w)) in got.iter().zip(&want).enumerate() {
            assert!(
                max_abs_diff(*g, *w) <= 1e-15,
                "case {case}: cubic point {k}: {g:?} != {w:?}"
            );
        }
        // nC = (3 - c)(n_a + n_b) / 4
        let mid = |a: V3, b: V3, c: f64| comb((3.0 - c) / 4.0, a, (3.0 - c) / 4.0, b, 0.0, b);
        let want = [
            n[0],
            n[1],
            n[2],
            mid(n[0], n[1], c01),
            mid(n[1], n[2], c12),
            mid(n[2], n[0], c20),
        ];
        let got = quad_points(&n);
        for (k, (g, w)) in got.iter().zip(&want).enumerate() {
            assert!(
                max_abs_diff(*g, *w) <= 1e-15,
                "case {case}: quadratic point {k}: {g:?} != {w:?}"
            );
        }
    }
}

/// The derivative at `t` of a smooth `f`, by the five-point stencil (exact for polynomials
/// up to degree four, so only rounding remains for the cubic).
fn deriv(f: impl Fn(f64) -> V3, t: f64) -> V3 {
    let h = 1e-3;
    let (a, b, c, d) = (f(t - 2.0 * h), f(t - h), f(t + h), f(t + 2.0 * h));
    [0, 1, 2].map(|i| (a[i] - 8.0 * b[i] + 8.0 * c[i] - d[i]) / (12.0 * h))
}

fn normalised(v: V3) -> V3 {
    let l = d3(v, v).sqrt();
    v.map(|x| x / l)
}

#[test]
fn cubic_value_and_derivative_are_exact_at_both_ends_of_every_edge() {
    let mut rng = Rng::new(2);
    let light = rng.unit_near([0.0, 0.0, 1.0], 0.8);
    let h = halfway(light);
    let m = material(0.5);
    let kd = 255.0 * m.diffuse;
    let tol = 1e-9;
    for case in 0..1000 {
        let n = rng.normals(0.7);
        let p = rng.any_triangle();
        let b = cubic_points(&n);
        let input = TriInput {
            p,
            n,
            material: &m,
            light,
            halfway: h,
            full_scale: FS,
        };
        let ch = channels(&input, Method::KaiCubic, [None; 3]).expect("channels");
        let s = ch.s.expect("s channel");
        for (a, z) in [(0usize, 1usize), (1, 2), (2, 0)] {
            // The edge from vertex a (t = 0) to vertex z (t = 1).
            let on_edge = |t: f64| {
                let mut l = [0.0; 3];
                l[a] = 1.0 - t;
                l[z] = t;
                eval_cubic(&b, l[0], l[1], l[2])
            };
            let phong = |t: f64| normalised(comb(1.0 - t, n[a], t, n[z], 0.0, n[z]));
            let c = d3(n[a], n[z]);
            let ends = [
                // (t, vertex normal, exact derivative n'(t) of the normalised Phong normal)
                (0.0, n[a], comb(1.0, n[z], -c, n[a], 0.0, n[a])), // n_z - c n_a
                (1.0, n[z], comb(c, n[z], -1.0, n[a], 0.0, n[a])), // c n_z - n_a
            ];
            for (t, nv, dn) in ends {
                let v = on_edge(t);
                assert!(
                    max_abs_diff(v, nv) <= tol,
                    "case {case}, edge {a}-{z}, t={t}: value {v:?} != {nv:?}"
                );
                let dv = deriv(on_edge, t);
                assert!(
                    max_abs_diff(dv, dn) <= tol,
                    "case {case}, edge {a}-{z}, t={t}: derivative {dv:?} != {dn:?}"
                );
                // The formula n'(0) = n1 - c n0 is the exact Phong normal's derivative.
                let dp = deriv(phong, t);
                assert!(
                    max_abs_diff(dp, dn) <= tol,
                    "case {case}, edge {a}-{z}, t={t}: Phong derivative {dp:?} != {dn:?}"
                );
                // In screen space: the channels' value at the vertex, and their derivative
                // along the edge vector (d/dt of d(P_a + t (P_z - P_a))).
                let pv = if t == 0.0 { p[a] } else { p[z] };
                let e = [p[z][0] - p[a][0], p[z][1] - p[a][1]];
                for (name, poly, dir, full) in [("d", &ch.d, light, kd), ("s", &s, h, 1.0)] {
                    let k = if name == "d" { kd } else { 1.0 };
                    let val = poly.eval(pv[0], pv[1]);
                    let want = k * d3(dir, nv);
                    assert!(
                        (val - want).abs() <= tol * full,
                        "case {case}, edge {a}-{z}, t={t}: {name} = {val}, want {want}"
                    );
                    let g = poly.gradient(pv[0], pv[1]);
                    let along = g[0] * e[0] + g[1] * e[1];
                    let want = k * d3(dir, dn);
                    assert!(
                        (along - want).abs() <= tol * full,
                        "case {case}, edge {a}-{z}, t={t}: d{name}/dt = {along}, want {want}"
                    );
                }
            }
        }
    }
}

/// The first-order product form of method.md section 6.
fn product_form(n: &[V3; 3], u: f64, v: f64, w: f64) -> V3 {
    let a = |i: usize, j: usize| 1.0 - d3(n[i], n[j]);
    let k = 1.0 + u * v * a(0, 1) + v * w * a(1, 2) + w * u * a(2, 0);
    comb(u * k, n[0], v * k, n[1], w * k, n[2])
}

/// The quadratic Bezier triangle, evaluated directly in Bernstein form.
fn quad_bernstein(b: &[V3; 6], u: f64, v: f64, w: f64) -> V3 {
    let terms = [
        (u * u, 0),
        (v * v, 1),
        (w * w, 2),
        (2.0 * u * v, 3),
        (2.0 * v * w, 4),
        (2.0 * w * u, 5),
    ];
    let mut out = [0.0; 3];
    for (k, i) in terms {
        for c in 0..3 {
            out[c] += k * b[i][c];
        }
    }
    out
}

#[test]
fn bezier_triangle_equals_the_product_form() {
    let mut rng = Rng::new(3);
    let light = rng.unit_near([0.0, 0.0, 1.0], 0.8);
    let h = halfway(light);
    let m = material(0.5);
    let kd = 255.0 * m.diffuse;
    for case in 0..2000 {
        let n = if case % 4 == 0 {
            [rng.unit(), rng.unit(), rng.unit()]
        } else {
            rng.normals(0.7)
        };
        let b = cubic_points(&n);
        for _ in 0..20 {
            let [u, v, w] = rng.barycentrics();
            let got = eval_cubic(&b, u, v, w);
            let want = product_form(&n, u, v, w);
            assert!(
                max_abs_diff(got, want) <= 1e-12,
                "case {case} at ({u}, {v}, {w}): {got:?} != {want:?}"
            );
        }
    }
    // The screen-space channels: d = 255 kd L.n and s = H.n of the product form (cubic), of
    // the quadratic Bezier triangle (kai-quad), at points inside the triangle; relative to the
    // channel's full scale (255 kd for d, 1 for s).
    let tol = 1e-9;
    for case in 0..2000 {
        let n = rng.normals(0.7);
        let p = rng.any_triangle();
        let input = TriInput {
            p,
            n,
            material: &m,
            light,
            halfway: h,
            full_scale: FS,
        };
        let cubic = channels(&input, Method::KaiCubic, [None; 3]).expect("cubic");
        let quad = channels(&input, Method::KaiQuad, [None; 3]).expect("quad");
        let qb = quad_points(&n);
        for _ in 0..10 {
            let l = rng.barycentrics();
            let [x, y] = point(&p, l);
            for (method, ch, nn) in [
                ("kai-cubic", &cubic, product_form(&n, l[0], l[1], l[2])),
                ("kai-quad", &quad, quad_bernstein(&qb, l[0], l[1], l[2])),
            ] {
                let d = ch.d.eval(x, y);
                let want = kd * d3(light, nn);
                assert!(
                    (d - want).abs() <= tol * kd,
                    "case {case} {method} at ({x}, {y}): d = {d}, want {want}"
                );
                let s = ch.s.as_ref().expect("s").eval(x, y);
                let want = d3(h, nn);
                assert!(
                    (s - want).abs() <= tol,
                    "case {case} {method} at ({x}, {y}): s = {s}, want {want}"
                );
            }
        }
    }
}
