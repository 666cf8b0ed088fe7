//! Editing a spec: another number of fraction bits for one register group (what `shadelsi
//! sweep` varies). The edited spec is validated like a spec file.
//!
//! For `F` fraction bits the group's format becomes `frac = F` and `width = max(old width,
//! integer bits + F + sign)`, so the integer part never shrinks below the base spec's (no new
//! overflow) and the register widens only when `F` needs it. The group's loads (`loads.d`,
//! `loads.s`, or `loads.z` and `loads.dz`: how many top bits of a register a command carries)
//! move with the register: each keeps the number of low bits it drops, but carries at least
//! the integer bits and the sign. So `F` is the register's fraction bits, and a load that
//! dropped k bits still has `F - k`.

use crate::{Fixed, Spec};

/// A register group whose fraction bits can be edited.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Group {
    /// `channels.d` (diffuse channel: f, D1, D2, D3).
    D,
    /// `channels.s` (specular-argument channel).
    S,
    /// `depth` (z and dz; `depth.zbuf_bits` is unchanged).
    Depth,
}

impl Group {
    /// The spec field of the group.
    pub fn field(&self) -> &'static str {
        match self {
            Group::D => "channels.d",
            Group::S => "channels.s",
            Group::Depth => "depth",
        }
    }
    /// The group's format in `s`.
    pub fn format(&self, s: &Spec) -> Fixed {
        match self {
            Group::D => s.channels.d,
            Group::S => s.channels.s,
            Group::Depth => s.depth.fixed(),
        }
    }
    /// The group's load widths in `s` (f, D1, D2, D3; or z, dz).
    pub fn loads(&self, s: &Spec) -> Vec<u32> {
        match self {
            Group::D => s.loads.d.to_vec(),
            Group::S => s.loads.s.to_vec(),
            Group::Depth => vec![s.loads.z, s.loads.dz],
        }
    }
}

/// `frac = f`, `width = max(width, int bits + f + sign)`.
fn edit(old: Fixed, f: u32) -> Fixed {
    let w = old.int_bits() + f + u32::from(old.signed);
    Fixed {
        width: old.width.max(w),
        frac: f,
        signed: old.signed,
    }
}

/// A load width for a register moved from `old` to `new`: the load keeps the number of low
/// bits it drops (`register width - load width`), but carries at least the integer bits and
/// the sign (the spec's rule).
fn moved_load(load: u32, old: Fixed, new: Fixed) -> u32 {
    let dropped = old.width.saturating_sub(load);
    new.width
        .saturating_sub(dropped)
        .max(new.width - new.frac)
        .min(new.width)
}

/// `base` with `group`'s fraction bits set to `f` and its loads moved with the register,
/// validated; the error says why the edited spec is invalid.
pub fn with_frac(base: &Spec, group: Group, f: u32) -> Result<Spec, String> {
    let mut s = base.clone();
    match group {
        Group::D => {
            let (o, n) = (s.channels.d, edit(s.channels.d, f));
            s.channels.d = n;
            s.loads.d = s.loads.d.map(|l| moved_load(l, o, n));
        }
        Group::S => {
            let (o, n) = (s.channels.s, edit(s.channels.s, f));
            s.channels.s = n;
            s.loads.s = s.loads.s.map(|l| moved_load(l, o, n));
        }
        Group::Depth => {
            let (o, n) = (s.depth.fixed(), edit(s.depth.fixed(), f));
            s.depth.width = n.width;
            s.depth.frac = n.frac;
            s.loads.z = moved_load(s.loads.z, o, n);
            s.loads.dz = moved_load(s.loads.dz, o, n);
        }
    }
    let label = format!("sweep {}.frac = {f}", group.field());
    s.validate(&label).map_err(|e| e.to_string())?;
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn more_fraction_bits_widen_the_register_and_move_the_loads() {
        let base = Spec::builtin();
        let d = base.channels.d;
        let s = with_frac(&base, Group::D, d.frac + 4).unwrap();
        assert_eq!(s.channels.d.frac, d.frac + 4);
        assert_eq!(s.channels.d.int_bits(), d.int_bits());
        assert_eq!(
            s.channels.d.width,
            d.width.max(d.int_bits() + d.frac + 4 + 1)
        );
        for (new, old) in s.loads.d.iter().zip(&base.loads.d) {
            assert_eq!(
                s.channels.d.width - new,
                (d.width - old).min(s.channels.d.frac),
                "a load keeps the low bits it drops"
            );
        }
        // Fewer bits keep the width (the integer part never shrinks).
        let s = with_frac(&base, Group::D, d.frac - 4).unwrap();
        assert_eq!(
            (s.channels.d.width, s.channels.d.frac),
            (d.width, d.frac - 4)
        );
    }
}
