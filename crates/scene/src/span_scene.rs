//! A synthetic scene whose top row is a span of a given length, with strongly curved normals:
//! what `shadelsi sweep` uses to find the span length at which the 1 LSB bound breaks.

use crate::math::normalize;
use crate::{halfway, Material, ScreenMesh, ScreenScene};

/// Rows of the synthetic triangle.
const ROWS: f64 = 8.0;

/// The scene of span length `len`: one triangle whose top row (y = 0.5) covers exactly
/// columns 0..len, 8 rows tall, normals 76 degrees apart across the row, depth falling from
/// 0.712 at the left to 0.3 at the right.
pub fn span_scene(len: u32) -> ScreenScene {
    let n = |v: [f64; 3]| normalize(v).unwrap_or([0.0, 0.0, 1.0]);
    let light = n([0.2, -0.3, 0.93]);
    // The right edge runs from (x1, 0) to (0, rows): at y = 0.5 it is at x1 (1 - 0.5/rows).
    let x1 = f64::from(len) * ROWS / (ROWS - 0.5);
    // Depth falls from left to right; the values are not short binary fractions, so rounding
    // them is not exact.
    let (z_left, z_right) = (0.712_345_67, 0.3);
    let p = [[0.0, 0.0, z_left], [x1, 0.0, z_right], [0.0, ROWS, z_left]];
    let mesh = ScreenMesh {
        positions: p.to_vec(),
        normals: vec![
            n([-0.6, -0.2, 0.77]),
            n([0.6, -0.2, 0.77]),
            n([-0.6, 0.3, 0.75]),
        ],
        triangles: vec![[0, 1, 2]],
        material: 0,
    };
    ScreenScene {
        name: format!("span-{len}"),
        width: x1.ceil() as u32 + 1,
        height: ROWS as u32,
        light,
        halfway: halfway(light),
        materials: vec![Material {
            ambient: 0.05,
            diffuse: 0.6,
            specular: 0.35,
            shininess: 12.0,
            ramp: None,
        }],
        meshes: vec![mesh],
        warnings: vec![],
        notes: vec![],
    }
}
