//! Which clocks and which signals a trace holds.

use crate::TraceError;
use shadelsi_hw::Signal;
use std::fmt;
use std::str::FromStr;

/// A half-open clock range `start..end`; `end` of `None` is open.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct ClockRange {
    pub start: u64,
    pub end: Option<u64>,
}

impl ClockRange {
    /// Every clock.
    pub const ALL: ClockRange = ClockRange {
        start: 0,
        end: None,
    };

    /// `start..end`; errors when the range is reversed or empty.
    pub fn new(start: u64, end: Option<u64>) -> Result<ClockRange, TraceError> {
        let r = ClockRange { start, end };
        r.check(&r.to_string())?;
        Ok(r)
    }

    fn check(&self, text: &str) -> Result<(), TraceError> {
        match self.end {
            Some(e) if e < self.start => Err(TraceError::Window {
                text: text.to_string(),
                msg: format!(
                    "the window is reversed: it ends (clock {e}) before it starts (clock {})",
                    self.start
                ),
            }),
            Some(e) if e == self.start => Err(TraceError::Window {
                text: text.to_string(),
                msg: format!(
                    "the window is empty: A..B holds clocks A to B-1, and {}..{e} holds none",
                    self.start
                ),
            }),
            _ => Ok(()),
        }
    }

    /// True when `clock` is in the range.
    #[inline]
    pub fn contains(&self, clock: u64) -> bool {
        clock >= self.start && !self.is_past(clock)
    }

    /// True when every clock from `clock` on is past the range.
    #[inline]
    pub fn is_past(&self, clock: u64) -> bool {
        self.end.is_some_and(|e| clock >= e)
    }
}

impl FromStr for ClockRange {
    type Err = TraceError;
    /// `A..B` (clocks A to B-1), `A..` (from A on) or `..B` (up to B-1).
    fn from_str(text: &str) -> Result<ClockRange, TraceError> {
        let bad = |msg: String| TraceError::Window {
            text: text.to_string(),
            msg,
        };
        let t = text.trim();
        let (a, b) = t.split_once("..").ok_or_else(|| {
            bad("expected A..B, A.. or ..B (clock numbers, B exclusive)".to_string())
        })?;
        let num = |s: &str, which: &str| -> Result<Option<u64>, TraceError> {
            let s = s.trim();
            if s.is_empty() {
                return Ok(None);
            }
            s.parse::<u64>().map(Some).map_err(|_| {
                bad(format!(
                    "the {which} `{s}` is not a clock number (expected A..B, A.. or ..B)"
                ))
            })
        };
        let r = ClockRange {
            start: num(a, "start")?.unwrap_or(0),
            end: num(b, "end")?,
        };
        r.check(text)?;
        Ok(r)
    }
}

impl fmt::Display for ClockRange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}..", self.start)?;
        if let Some(e) = self.end {
            write!(f, "{e}")?;
        }
        Ok(())
    }
}

/// The part of a run a trace holds: a clock range and a signal filter.
///
/// The filter lists signal names (`array.d.f`) or scopes (`array`, `array.d`: every signal
/// under it); `None` keeps every signal. Selected signals keep the chip's signal order. Stopping
/// the run early (`max_clocks`) is up to the caller; [`ClockRange::end`] tells where a window ends.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Window {
    pub clocks: ClockRange,
    pub signals: Option<Vec<String>>,
}

impl Window {
    /// Every clock and every signal.
    pub fn all() -> Window {
        Window::default()
    }

    /// Keep only the clocks in `range` (parsed from `A..B`, `A..` or `..B`).
    pub fn with_clocks(mut self, range: &str) -> Result<Window, TraceError> {
        self.clocks = range.parse()?;
        Ok(self)
    }

    /// Keep only these signals (or scopes).
    pub fn with_signals<I, S>(mut self, names: I) -> Window
    where
        I: IntoIterator<Item = S>,
        S: Into<String>,
    {
        self.signals = Some(names.into_iter().map(Into::into).collect());
        self
    }

    /// True when `clock` is in the window.
    #[inline]
    /// The clock the run stops at: the end of the window (nothing after it is traced) or
    /// `max_clocks`, whichever comes first. An error when `max_clocks` is 0 or stops the run
    /// before the window starts.
    pub fn run_limit(&self, max_clocks: Option<u64>) -> Result<Option<u64>, String> {
        let start = self.clocks.start;
        match max_clocks {
            Some(0) => return Err("--max-clocks: must be at least 1".to_string()),
            Some(m) if m <= start => {
                return Err(format!(
                    "--cycles {}: the window starts at clock {start}, but --max-clocks {m} \
                     stops the run before it",
                    self.clocks
                ))
            }
            _ => {}
        }
        Ok(match (max_clocks, self.clocks.end) {
            (Some(m), Some(e)) => Some(m.min(e)),
            (m, e) => m.or(e),
        })
    }
    pub fn contains(&self, clock: u64) -> bool {
        self.clocks.contains(clock)
    }

    /// The indices into `signals` the window keeps, in signal order. Errors on a name that is
    /// neither a signal nor a scope, naming it and listing the valid signals.
    pub fn select(&self, signals: &[Signal]) -> Result<Vec<usize>, TraceError> {
        let Some(names) = &self.signals else {
            return Ok((0..signals.len()).collect());
        };
        let mut keep = vec![false; signals.len()];
        for name in names {
            let name = name.trim();
            let mut found = false;
            for (i, s) in signals.iter().enumerate() {
                let under = s
                    .name
                    .strip_prefix(name)
                    .is_some_and(|rest| rest.is_empty() || rest.starts_with('.'));
                if under && !name.is_empty() {
                    keep[i] = true;
                    found = true;
                }
            }
            if !found {
                return Err(TraceError::UnknownSignal {
                    name: name.to_string(),
                    valid: signals.iter().map(|s| s.name.clone()).collect(),
                });
            }
        }
        Ok((0..signals.len()).filter(|&i| keep[i]).collect())
    }
}

/// The [`shadelsi_hw::Probe::wanted`] set of the selected signals `sel` (all signals when one
/// is past the set's 64 bits).
pub(crate) fn wanted(sel: &[usize]) -> u64 {
    sel.iter()
        .fold(0, |m, &i| if i < 64 { m | 1 << i } else { u64::MAX })
}

/// CSV and JSON Lines need distinct column names, none of them `clock`.
pub(crate) fn check_columns(signals: &[Signal], sel: &[usize]) -> Result<(), TraceError> {
    let mut seen = std::collections::HashSet::new();
    for &i in sel {
        let n = signals[i].name.as_str();
        if n == "clock" {
            return Err(TraceError::Config(
                "a signal named `clock` clashes with the clock column".to_string(),
            ));
        }
        if !seen.insert(n) {
            return Err(TraceError::Config(format!(
                "signal `{n}` appears twice in the signal list"
            )));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges() {
        let r: ClockRange = "5..20".parse().unwrap();
        assert_eq!((r.start, r.end), (5, Some(20)));
        assert!(r.contains(5) && r.contains(19) && !r.contains(20) && !r.contains(4));
        let r: ClockRange = "7..".parse().unwrap();
        assert_eq!((r.start, r.end), (7, None));
        let r: ClockRange = "..3".parse().unwrap();
        assert_eq!((r.start, r.end), (0, Some(3)));
        assert_eq!("..".parse::<ClockRange>().unwrap(), ClockRange::ALL);
        let e = "20..5".parse::<ClockRange>().unwrap_err().to_string();
        assert!(e.contains("`20..5`") && e.contains("reversed"), "{e}");
        let e = "5..5".parse::<ClockRange>().unwrap_err().to_string();
        assert!(e.contains("empty"), "{e}");
        let e = "5-9".parse::<ClockRange>().unwrap_err().to_string();
        assert!(e.contains("expected A..B"), "{e}");
        let e = "a..9".parse::<ClockRange>().unwrap_err().to_string();
        assert!(e.contains("`a`"), "{e}");
        assert!(ClockRange::new(3, Some(2)).is_err());
        assert_eq!(ClockRange::new(3, Some(9)).unwrap().to_string(), "3..9");
    }
}
