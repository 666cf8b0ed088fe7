//! The mode table's checks: each mode's code, channels and degree; its adder schedule steps
//! every forward difference of its channels once a pixel, in an order that reads each addend
//! before it changes; TRI and SPAN load each register the schedule reads exactly once (the
//! per-span ones per span); every method it lists exists and can use it. These are the assumptions of the error budget
//! (`budget.rs`: each channel is a polynomial of the mode's degree, loaded at its load widths
//! and stepped by forward differences) and of the setup, which fills exactly these registers.

use super::Check;
use crate::{mask, ModeSpec, RegId, Spec, SpecError, CHANNEL_NAMES, MAX_PHASES, METHODS};

impl Spec {
    /// The mode table: at least one mode, each valid, and each method covered.
    pub(super) fn check_modes(&self, c: &Check) -> Result<(), SpecError> {
        if self.modes.is_empty() {
            return Err(c.err("modes", "expected at least one mode".into()));
        }
        for (mi, m) in self.modes.iter().enumerate() {
            self.check_mode(c, mi, m)?;
        }
        self.check_methods(c)
    }

    /// One mode: its code, name, degree, channels, adder schedule and loaded registers.
    fn check_mode(&self, c: &Check, mi: usize, m: &ModeSpec) -> Result<(), SpecError> {
        let f = |s: &str| format!("modes[{mi}].{s}");
        if u64::from(m.code) > mask(self.bus.mode_bits) {
            return Err(c.err(
                &f("code"),
                format!(
                    "expected 0 to {} (bus.mode_bits), got {}",
                    mask(self.bus.mode_bits),
                    m.code
                ),
            ));
        }
        if let Some(o) = self.modes[..mi].iter().find(|o| o.code == m.code) {
            return Err(c.err(
                &f("code"),
                format!("code {} is already used by mode {}", m.code, o.name),
            ));
        }
        if self.modes[..mi].iter().any(|o| o.name == m.name) {
            return Err(c.err(
                &f("name"),
                format!("mode name `{}` is already used by another mode", m.name),
            ));
        }
        if !(1..=3).contains(&m.degree) {
            return Err(c.err(&f("degree"), format!("expected 1 to 3, got {}", m.degree)));
        }
        for (k, ch) in m.channels.iter().enumerate() {
            if !CHANNEL_NAMES.contains(&ch.as_str()) {
                return Err(c.err(
                    &f("channels"),
                    format!("unknown channel `{ch}`, expected one of d, s"),
                ));
            }
            if m.channels[..k].contains(ch) {
                return Err(c.err(&f("channels"), format!("channel `{ch}` is listed twice")));
            }
        }
        if !m.channels.iter().any(|ch| ch == "d") {
            return Err(c.err(
                &f("channels"),
                "expected channel d: the output stage adds the diffuse tap of every pixel".into(),
            ));
        }
        if m.specular_table && !m.channels.iter().any(|ch| ch == "s") {
            return Err(c.err(
                &f("specular_table"),
                "the power table is addressed by channel s, which this mode lacks".into(),
            ));
        }
        if m.phases.is_empty() {
            return Err(c.err(&f("phases"), "expected at least one phase".into()));
        }
        if m.phases.len() > MAX_PHASES {
            return Err(c.err(
                &f("phases"),
                format!(
                    "the model supports up to {MAX_PHASES} clocks per pixel, got {}",
                    m.phases.len()
                ),
            ));
        }
        for (pi, p) in m.phases.iter().enumerate() {
            self.check_phase(c, mi, pi, p)?;
        }
        for (list, name) in [(&m.tri_regs, "tri_regs"), (&m.span_regs, "span_regs")] {
            for r in list {
                if RegId::parse(r).is_none() {
                    return Err(c.err(&f(name), format!("unknown register `{r}`")));
                }
            }
        }
        self.check_schedule(c, mi, m)?;
        self.check_mode_loads(c, mi, m)
    }

    /// One clock phase of mode `mi`: each adder sums a register and the next difference of
    /// its own channel, within the array's adders, each register written once.
    fn check_phase(
        &self,
        c: &Check,
        mi: usize,
        pi: usize,
        p: &[[String; 2]],
    ) -> Result<(), SpecError> {
        let f = |s: &str| format!("modes[{mi}].{s}");
        if p.len() > self.timing.adders as usize {
            return Err(c.err(
                &f(&format!("phases[{pi}]")),
                format!(
                    "uses {} adders, the array has {}",
                    p.len(),
                    self.timing.adders
                ),
            ));
        }
        let mut dsts = Vec::new();
        for (ai, pair) in p.iter().enumerate() {
            for r in pair {
                if RegId::parse(r).is_none() {
                    return Err(c.err(
                        &f(&format!("phases[{pi}][{ai}]")),
                        format!("unknown register `{r}`, expected c.r with c in d, s and r in f, d1, d2, d3"),
                    ));
                }
            }
            let d = RegId::parse(&pair[0]).unwrap();
            let a = RegId::parse(&pair[1]).unwrap();
            if d.chan != a.chan || a.idx != d.idx + 1 {
                return Err(c.err(
                    &f(&format!("phases[{pi}][{ai}]")),
                    format!(
                        "an adder sums a register and the next difference of its own channel, got {} + {}",
                        pair[0], pair[1]
                    ),
                ));
            }
            if dsts.contains(&d) {
                return Err(c.err(
                    &f(&format!("phases[{pi}][{ai}]")),
                    format!("register {} is written twice in one phase", pair[0]),
                ));
            }
            dsts.push(d);
        }
        Ok(())
    }

    /// The adder schedule steps each channel of the mode as a polynomial of its degree: for
    /// every register r below the top difference, `r += next(r)` once a pixel (else the channel
    /// stands still or steps twice), and never in a later phase than `next(r)` takes its own
    /// step (else r adds the next pixel's difference); nothing outside the mode's channels
    /// and degree is stepped.
    fn check_schedule(&self, c: &Check, mi: usize, m: &ModeSpec) -> Result<(), SpecError> {
        let f = |s: &str| format!("modes[{mi}].{s}");
        // The phase of each register's step, per flat register index.
        let mut phase_of: [Option<usize>; 8] = [None; 8];
        for (pi, p) in m.phases.iter().enumerate() {
            for (ai, pair) in p.iter().enumerate() {
                let d = RegId::parse(&pair[0]).unwrap();
                let at = f(&format!("phases[{pi}][{ai}]"));
                if !m
                    .channels
                    .contains(&CHANNEL_NAMES[d.chan as usize].to_string())
                    || u32::from(d.idx) >= m.degree
                {
                    return Err(c.err(
                        &at,
                        format!(
                            "steps {}, outside the mode's channels ({}) and degree {}",
                            pair[0],
                            m.channels.join(", "),
                            m.degree
                        ),
                    ));
                }
                if let Some(q) = phase_of[d.flat()] {
                    return Err(c.err(
                        &at,
                        format!(
                            "{} is stepped in phases {q} and {pi}: a pixel steps each difference once",
                            pair[0]
                        ),
                    ));
                }
                phase_of[d.flat()] = Some(pi);
            }
        }
        for ch in &m.channels {
            let chan = CHANNEL_NAMES.iter().position(|n| n == ch).unwrap() as u8;
            for idx in 0..m.degree as u8 {
                let r = RegId { chan, idx };
                let Some(p) = phase_of[r.flat()] else {
                    return Err(c.err(
                        &f("phases"),
                        format!(
                            "no adder steps {} (expected [\"{}\", \"{}\"]): a channel of degree {} steps f and each difference below the top one every pixel",
                            r.name(),
                            r.name(),
                            RegId { chan, idx: idx + 1 }.name(),
                            m.degree
                        ),
                    ));
                };
                let next = RegId { chan, idx: idx + 1 };
                if let Some(q) = phase_of[next.flat()] {
                    if q < p {
                        return Err(c.err(
                            &f(&format!("phases[{p}]")),
                            format!(
                                "{} is stepped in phase {p}, after {} changes in phase {q}: it would add the next pixel's difference",
                                r.name(),
                                next.name()
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// TRI and SPAN load each register the schedule reads exactly once: f and every
    /// difference below the top one per span (they change with the scanline), the top
    /// difference per triangle or per span, and nothing else (the setup fills no other).
    fn check_mode_loads(&self, c: &Check, mi: usize, m: &ModeSpec) -> Result<(), SpecError> {
        let f = |s: &str| format!("modes[{mi}].{s}");
        let mut seen: Vec<RegId> = Vec::new();
        for (list, name) in [(&m.tri_regs, "tri_regs"), (&m.span_regs, "span_regs")] {
            for (k, r) in list.iter().enumerate() {
                let id = RegId::parse(r).unwrap();
                let at = f(&format!("{name}[{k}]"));
                if seen.contains(&id) {
                    return Err(c.err(
                        &at,
                        format!("register {r} is loaded twice (each register is loaded once, by TRI or by SPAN)"),
                    ));
                }
                seen.push(id);
                let in_mode = m
                    .channels
                    .contains(&CHANNEL_NAMES[id.chan as usize].to_string())
                    && u32::from(id.idx) <= m.degree;
                if !in_mode {
                    return Err(c.err(
                        &at,
                        format!(
                            "register {r} is outside the mode's channels ({}) and degree {}: nothing reads it",
                            m.channels.join(", "),
                            m.degree
                        ),
                    ));
                }
                if name == "tri_regs" && u32::from(id.idx) < m.degree {
                    return Err(c.err(
                        &at,
                        format!(
                            "register {r} changes from one scanline to the next: only the top difference (d{}) may be loaded per triangle; load {r} in span_regs",
                            m.degree
                        ),
                    ));
                }
            }
        }
        for ch in &m.channels {
            let chan = CHANNEL_NAMES.iter().position(|n| n == ch).unwrap() as u8;
            for idx in 0..=m.degree as u8 {
                let r = RegId { chan, idx };
                if !seen.contains(&r) {
                    let list = if u32::from(idx) < m.degree {
                        "span_regs"
                    } else {
                        "tri_regs (or span_regs)"
                    };
                    return Err(c.err(
                        &f(list.split(' ').next().unwrap()),
                        format!(
                            "register {} is read by the adders but never loaded: expected it in {list}",
                            r.name()
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Every method a mode lists is known, listed once, and fits the mode (the mode's degree is
    /// at least the method's; the setup would pass over it without a word). Whether a method
    /// has a mode with the power table is the setup's question: a spec without one is a
    /// diffuse-only chip, and the setup refuses a glossy material on it.
    fn check_methods(&self, c: &Check) -> Result<(), SpecError> {
        for (mi, m) in self.modes.iter().enumerate() {
            for (k, name) in m.methods.iter().enumerate() {
                let at = format!("modes[{mi}].methods[{k}]");
                let Some(need) = METHODS.iter().find(|n| n.name == name) else {
                    let known: Vec<&str> = METHODS.iter().map(|n| n.name).collect();
                    return Err(c.err(
                        &at,
                        format!(
                            "unknown method `{name}`, expected one of {}",
                            known.join(", ")
                        ),
                    ));
                };
                if m.degree < need.degree {
                    return Err(c.err(
                        &at,
                        format!(
                            "method {name} needs degree {}, the mode has {}",
                            need.degree, m.degree
                        ),
                    ));
                }
                if m.methods[..k].contains(name) {
                    return Err(c.err(&at, format!("method {name} is listed twice")));
                }
            }
        }
        Ok(())
    }
}
