//! Small 3-vector helpers.

pub type V3 = [f64; 3];

pub fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
pub fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub fn scale(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
pub fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
pub fn length(a: V3) -> f64 {
    dot(a, a).sqrt()
}
/// The unit vector along `a`, or None for a zero, NaN or infinite vector. The vector is
/// first divided by its largest component, so that a finite vector as long as 1e200 (whose
/// squared length overflows) or as short as 1e-200 (underflows) still has its direction.
pub fn normalize(a: V3) -> Option<V3> {
    let m = a.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    if !(m > 0.0 && m.is_finite()) {
        return None;
    }
    // Ordinary vectors are normalised as they always were (bit for bit); only those whose
    // squared length would overflow or underflow are scaled first.
    let a = if (1e-150..=1e150).contains(&m) {
        a
    } else {
        [a[0] / m, a[1] / m, a[2] / m]
    };
    let l = length(a);
    if l > 0.0 && l.is_finite() {
        Some(scale(a, 1.0 / l))
    } else {
        None
    }
}
