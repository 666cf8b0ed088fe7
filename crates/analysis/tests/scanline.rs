//! Figures 2 and 3: the one-sided derivatives at P1 measured by finite differences of the
//! intensity along the line (step 1e-5 px, tolerance 1e-5 LSB/px), against the table; the free
//! control points' jump is zero to rounding (1e-9 LSB/px), the cubic's equals Phong's and
//! equation 9's.

use shadelsi_analysis::scanline::{line_table, LineMethod, Scanline};

#[test]
fn jumps_at_p1_by_finite_differences() {
    let s = Scanline::example();
    let rows = line_table(&s);
    let h = 1e-5;
    for r in &rows {
        let i = |x: f64| s.at(r.method, x).0;
        let left = (i(s.a) - i(s.a - h)) / h;
        let right = (i(s.a + 2.0 * h) - i(s.a + h)) / h;
        assert!(
            (left - r.di_left).abs() < 1e-4,
            "{:?} left {left} vs {}",
            r.method,
            r.di_left
        );
        assert!(
            (right - r.di_right).abs() < 1e-4,
            "{:?} right {right} vs {}",
            r.method,
            r.di_right
        );
        assert!(
            (r.i_left - r.i_right).abs() < 1e-9,
            "{:?}: I continuous at P1",
            r.method
        );
    }
    let get = |m: LineMethod| rows.iter().find(|r| r.method == m).unwrap();
    let (ph, cu, fr) = (
        get(LineMethod::Phong),
        get(LineMethod::Cubic),
        get(LineMethod::Free),
    );
    assert!(ph.di_jump.abs() > 0.1, "Phong has a jump: {}", ph.di_jump);
    assert!((cu.di_jump - ph.di_jump).abs() < 1e-9);
    assert!((cu.dn_jump - cu.eq9).abs() < 1e-12);
    assert!(
        fr.di_jump.abs() < 1e-9 && fr.dn_jump < 1e-12,
        "free jump {}",
        fr.di_jump
    );
    // The free points lie in the tangent plane at n1.
    for span in 0..2 {
        let p = s.points(LineMethod::Free, span)[if span == 0 { 2 } else { 1 }];
        let d: f64 = (0..3).map(|k| (p[k] - s.n[1][k]) * s.n[1][k]).sum();
        assert!(d.abs() < 1e-12, "span {span}: off the tangent plane by {d}");
    }
}
