//! Whether a material's terms fit the registers of the chip it is drawn on (the spec in
//! [`crate::Limits`]): channel d holds `FS diffuse N.L` (and Gouraud's vertex intensities,
//! `FS (diffuse N.L + specular (N.H)^m)`) in output LSB, so `FS (diffuse + specular)` must be
//! within its range. The ambient register and the power-table entries need no such check:
//! the setup clamps them to their formats' largest value, which is above the full scale, where
//! the output stage saturates the pixel anyway (the clamp cannot change a pixel).

use crate::{Limits, Material};

/// The largest diffuse (and diffuse + specular) a material may have on `limits`' chip: channel
/// d's largest value over the full scale.
pub fn max_diffuse(limits: &Limits) -> f64 {
    let spec = limits.spec();
    let d = spec.channels.d;
    let top = if d.signed { d.width - 1 } else { d.width };
    let largest = shadelsi_spec::mask(top) as f64 * d.lsb();
    largest / spec.output.full_scale()
}

/// None when `m` fits; else the field (below `label`, like `materials.shiny`) and why not.
pub fn check(limits: &Limits, label: &str, m: &Material) -> Option<(String, String)> {
    let max = max_diffuse(limits);
    let spec = limits.spec();
    let why = |what: &str, v: f64| {
        // `255 x (diffuse + specular)`, not `255 x diffuse + specular`.
        let term = if what.contains(' ') {
            format!("({what})")
        } else {
            what.to_string()
        };
        format!(
            "{what} must be 0 to {max:.4}, got {v}: channel d ({}, below 2^{} output LSB) holds {} x {term} at N.L = 1",
            spec.channels.d.q(),
            spec.channels.d.int_bits(),
            spec.output.full_scale(),
        )
    };
    if m.diffuse > max {
        return Some((format!("{label}.diffuse"), why("diffuse", m.diffuse)));
    }
    if m.diffuse + m.specular > max {
        return Some((
            format!("{label}.specular"),
            format!(
                "{} (Gouraud shading carries the specular term in channel d too)",
                why("diffuse + specular", m.diffuse + m.specular)
            ),
        ));
    }
    None
}
