//! The camera: the view frame and the projection to screen space.
//!
//! The camera frame is right-handed in world space: forward `f` = normalise(target - eye),
//! right `r` = normalise(f x up), true up `u` = r x f. The screen frame is (x right, y down,
//! z toward the viewer) = (r, -u, -f): a vector `v` has screen-frame components
//! `(v.r, -(v.u), -(v.f))`. Normals and a world-space light direction are carried over that
//! way, so N.L is unchanged and V = (0, 0, 1).

use crate::math::{cross, dot, length, normalize, scale, sub, V3};

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Projection {
    /// Pixels per unit at unit distance (the focal length in pixels).
    Perspective { focal: f64 },
    /// Pixels per world unit.
    Orthographic { scale: f64 },
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Camera {
    pub eye: V3,
    pub right: V3,
    pub up: V3,
    pub forward: V3,
    pub near: f64,
    pub far: f64,
    pub projection: Projection,
    pub cx: f64,
    pub cy: f64,
}

/// Why a camera is not usable: (field suffix, message).
pub(crate) type CameraProblem = (&'static str, String);

impl Camera {
    /// The view frame from eye, target and up.
    pub fn frame(eye: V3, target: V3, up: V3) -> Result<(V3, V3, V3), CameraProblem> {
        let view = sub(target, eye);
        if view.iter().any(|c| !c.is_finite()) {
            return Err((
                "target",
                "the target is too far from the eye (target - eye overflows a 64-bit float)"
                    .to_string(),
            ));
        }
        let forward = normalize(view).ok_or(("target", "the target is at the eye".to_string()))?;
        let up_n = normalize(up).ok_or(("up", "zero-length up vector".to_string()))?;
        let side = cross(forward, up_n);
        if length(side) < 1e-9 {
            return Err((
                "up",
                "the up vector is parallel to the view direction".to_string(),
            ));
        }
        let right = scale(side, 1.0 / length(side));
        let true_up = cross(right, forward);
        Ok((right, true_up, forward))
    }

    /// Screen-frame components of a direction (normals, the light).
    pub fn direction_to_screen(&self, v: V3) -> V3 {
        [dot(v, self.right), -dot(v, self.up), -dot(v, self.forward)]
    }

    /// Distance along the view direction.
    pub fn depth(&self, p: V3) -> f64 {
        dot(sub(p, self.eye), self.forward)
    }

    /// Screen position of a world point: x, y in pixels (y down), z in [0, 1] for depths in
    /// [near, far], larger nearer. Perspective: z = near / depth; orthographic:
    /// z = (far - depth) / (far - near). None for a point at or behind the eye (perspective).
    pub fn project(&self, p: V3) -> Option<V3> {
        let q = sub(p, self.eye);
        let (xc, yc, d) = (dot(q, self.right), dot(q, self.up), dot(q, self.forward));
        match self.projection {
            Projection::Perspective { focal } => {
                if d <= 0.0 {
                    return None;
                }
                Some([
                    self.cx + focal * xc / d,
                    self.cy - focal * yc / d,
                    self.near / d,
                ])
            }
            Projection::Orthographic { scale } => Some([
                self.cx + scale * xc,
                self.cy - scale * yc,
                (self.far - d) / (self.far - self.near),
            ]),
        }
    }
}
