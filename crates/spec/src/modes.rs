//! The mode table: per mode its code, channels, polynomial degree, the adder schedule of
//! each clock phase, and the registers its TRI and SPAN commands load.

use crate::{RegId, Spec, CHANNELS, CHANNEL_NAMES};
use serde::{Deserialize, Serialize};

/// One entry of the mode table.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModeSpec {
    pub name: String,
    pub code: u32,
    /// Host methods that use this mode.
    pub methods: Vec<String>,
    /// Polynomial degree of each channel along x.
    pub degree: u32,
    /// Channels in use ("d", "s").
    pub channels: Vec<String>,
    /// Whether the output stage adds a power-table entry addressed by channel s.
    pub specular_table: bool,
    /// Adder assignment per clock phase: each entry is [destination, addend]; the destination
    /// register takes destination + addend on the clock edge. One pixel takes `phases.len()`
    /// clocks.
    pub phases: Vec<Vec<[String; 2]>>,
    /// Registers loaded once per triangle (TRI command), in word order after dz.
    pub tri_regs: Vec<String>,
    /// Registers loaded per span (SPAN command), in word order after z.
    pub span_regs: Vec<String>,
}

/// The most clock phases (clocks per pixel) a mode may have in the model.
pub const MAX_PHASES: usize = 2;
/// Mode codes the model's mode decoder can hold (`2^bus.mode_bits` at most).
pub const MAX_MODES: usize = 8;

/// A host shading method as the mode table names it (the setup's `Method`; the suite checks
/// the two agree): its name, the polynomial degree it needs, and whether it has a specular
/// term (and so needs a mode with the power table for a glossy material).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MethodNeeds {
    pub name: &'static str,
    pub degree: u32,
    pub specular: bool,
}

/// Every method a mode may list (`modes[i].methods`).
pub const METHODS: [MethodNeeds; 5] = [
    MethodNeeds {
        name: "gouraud",
        degree: 1,
        specular: false,
    },
    MethodNeeds {
        name: "bishop",
        degree: 2,
        specular: true,
    },
    MethodNeeds {
        name: "kai-quad",
        degree: 2,
        specular: true,
    },
    MethodNeeds {
        name: "kai-cubic",
        degree: 3,
        specular: true,
    },
    MethodNeeds {
        name: "kai-smooth",
        degree: 3,
        specular: true,
    },
];

/// A mode with its register references resolved.
#[derive(Debug, Clone)]
pub struct Mode {
    pub name: String,
    pub code: u32,
    pub methods: Vec<String>,
    pub degree: u32,
    pub channels: Vec<u8>,
    pub specular_table: bool,
    /// Per phase, per adder: (destination, addend).
    pub phases: Vec<Vec<(RegId, RegId)>>,
    pub tri_regs: Vec<RegId>,
    pub span_regs: Vec<RegId>,
}

impl Mode {
    pub fn clocks_per_pixel(&self) -> u32 {
        self.phases.len() as u32
    }
    /// Per phase and channel: the bit mask of registers (f = bit 0 .. D2 = bit 2) that take
    /// their next difference ([`crate::step_registers`]); the validator allows only `r +=
    /// next(r)` within one channel, each register at most once a phase.
    pub fn step_masks(&self) -> [[u8; CHANNELS]; MAX_PHASES] {
        let mut steps = [[0; CHANNELS]; MAX_PHASES];
        for (pi, p) in self.phases.iter().enumerate() {
            for (d, _) in p {
                steps[pi][d.chan as usize] |= 1 << d.idx;
            }
        }
        steps
    }
    /// Distinct adders used (the widest phase).
    pub fn adders_used(&self) -> usize {
        self.phases.iter().map(|p| p.len()).max().unwrap_or(0)
    }
}

impl Spec {
    /// Resolve the mode table.
    pub fn modes(&self) -> Vec<Mode> {
        self.modes
            .iter()
            .map(|m| Mode {
                name: m.name.clone(),
                code: m.code,
                methods: m.methods.clone(),
                degree: m.degree,
                channels: m
                    .channels
                    .iter()
                    .map(|c| CHANNEL_NAMES.iter().position(|n| n == c).unwrap() as u8)
                    .collect(),
                specular_table: m.specular_table,
                phases: m
                    .phases
                    .iter()
                    .map(|p| {
                        p.iter()
                            .map(|[d, a]| (RegId::parse(d).unwrap(), RegId::parse(a).unwrap()))
                            .collect()
                    })
                    .collect(),
                tri_regs: m
                    .tri_regs
                    .iter()
                    .map(|r| RegId::parse(r).unwrap())
                    .collect(),
                span_regs: m
                    .span_regs
                    .iter()
                    .map(|r| RegId::parse(r).unwrap())
                    .collect(),
            })
            .collect()
    }

    /// The mode with this name.
    pub fn mode_by_name(&self, name: &str) -> Option<Mode> {
        self.modes().into_iter().find(|m| m.name == name)
    }
}
