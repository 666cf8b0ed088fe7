//! A variant of a base spec: register fraction bits through `shadelsi_spec::edit::with_frac`
//! (the register widens and its loads move with it, as `shadelsi sweep` does), then field
//! edits of the spec's JSON (`"timing.span_queue": 8`, `"modes.cubic2.phases": [...]`), then
//! the whole spec validated as a spec file is. An invalid variant is a reason, not an error
//! of the run: its points are reported with it.

use serde::{Deserialize, Serialize};
use serde_json::Value;
use shadelsi_spec::edit::{with_frac, Group};
use shadelsi_spec::Spec;
use std::collections::BTreeMap;

/// A variant as the grid file writes it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VariantDef {
    pub id: String,
    /// Fraction bits per register group (`d`, `s`, `depth`).
    #[serde(default)]
    pub frac: BTreeMap<String, u32>,
    /// Field edits: a dotted path into the spec's JSON (an array element by index or by its
    /// `name`) and the value it takes.
    #[serde(default)]
    pub set: BTreeMap<String, Value>,
}

/// The group of a `frac` key.
pub fn group(name: &str) -> Option<Group> {
    [Group::D, Group::S, Group::Depth]
        .into_iter()
        .find(|g| g.field().rsplit('.').next() == Some(name))
}

impl VariantDef {
    /// The variant of no edits.
    pub fn base() -> VariantDef {
        VariantDef {
            id: "base".into(),
            frac: BTreeMap::new(),
            set: BTreeMap::new(),
        }
    }

    /// A check of the edits' names (their values are checked on the spec): the field and
    /// what is wrong.
    pub fn check(&self) -> Result<(), (String, String)> {
        for g in self.frac.keys() {
            if group(g).is_none() {
                return Err((
                    format!("frac.{g}"),
                    "expected a register group: d, s or depth".into(),
                ));
            }
        }
        for p in self.set.keys() {
            if p.is_empty() || p.split('.').any(str::is_empty) {
                return Err((
                    format!("set.{p}"),
                    "expected a dotted path such as timing.span_queue".into(),
                ));
            }
        }
        Ok(())
    }
}

/// The element of `v` at one path segment: an object's key, an array's index or the element
/// whose `name` is the segment.
fn step<'a>(v: &'a mut Value, seg: &str) -> Option<&'a mut Value> {
    match v {
        Value::Object(m) => m.get_mut(seg),
        Value::Array(a) => {
            let i = match seg.parse::<usize>() {
                Ok(i) => i,
                Err(_) => a
                    .iter()
                    .position(|e| e.get("name").and_then(Value::as_str) == Some(seg))?,
            };
            a.get_mut(i)
        }
        _ => None,
    }
}

/// Set `path` in `v` to `value`; the last segment of an object may be new (the spec's parser
/// then names an unknown field).
fn set_path(v: &mut Value, path: &str, value: &Value) -> Result<(), String> {
    let segs: Vec<&str> = path.split('.').collect();
    let (last, parents) = segs.split_last().ok_or("empty path")?;
    let mut cur = v;
    for (k, seg) in parents.iter().enumerate() {
        cur = step(cur, seg)
            .ok_or_else(|| format!("set {path}: the spec has no `{}`", segs[..=k].join(".")))?;
    }
    match cur {
        Value::Object(m) => {
            m.insert((*last).to_string(), value.clone());
        }
        other => {
            let slot =
                step(other, last).ok_or_else(|| format!("set {path}: the spec has no `{path}`"))?;
            *slot = value.clone();
        }
    }
    Ok(())
}

/// Whether `base` has the field `path` of a `set` edit (to be given `value`): a segment that
/// names nothing, or a new last key the spec's parser does not know (a typo such as
/// `bus.widthh`), is the grid's error, not an invalid variant. A new key the parser knows
/// (a field left out when it has its default, as `bus.packing`) is fine.
pub fn check_set(base: &Spec, path: &str, value: &Value) -> Result<(), String> {
    let mut j = serde_json::to_value(base).map_err(|e| e.to_string())?;
    let mut walk = j.clone();
    let mut cur = &mut walk;
    let segs: Vec<&str> = path.split('.').collect();
    for (k, seg) in segs.iter().enumerate() {
        let is_object = cur.is_object();
        if let Some(next) = step(cur, seg) {
            cur = next;
            continue;
        }
        let known = k + 1 == segs.len() && is_object && {
            set_path(&mut j, path, value)?;
            match serde_json::from_value::<Spec>(j) {
                Err(e) => !e.to_string().starts_with("unknown field"),
                Ok(_) => true,
            }
        };
        return if known {
            Ok(())
        } else {
            Err(format!("the spec has no `{}`", segs[..=k].join(".")))
        };
    }
    Ok(())
}

/// `base` with the variant's edits, validated; `label` (the point's spec id) names it in the
/// reason when it is invalid.
pub fn apply(base: &Spec, v: &VariantDef, label: &str) -> Result<Spec, String> {
    let mut s = base.clone();
    for (g, &f) in &v.frac {
        let group = group(g).ok_or_else(|| format!("{label}: frac.{g}: not a register group"))?;
        s = with_frac(&s, group, f).map_err(|e| format!("{label}: frac.{g} = {f}: {e}"))?;
    }
    if !v.set.is_empty() {
        let mut j = serde_json::to_value(&s).map_err(|e| format!("{label}: {e}"))?;
        for (p, val) in &v.set {
            set_path(&mut j, p, val).map_err(|e| format!("{label}: {e}"))?;
        }
        // From the value, not its text: a position in the explorer's own JSON helps nobody.
        s = serde_json::from_value(j).map_err(|e| format!("{label}: {e}"))?;
    }
    s.validate(label).map_err(|e| e.to_string())?;
    Ok(s)
}

/// The spec's hash: 64-bit FNV-1a of its JSON (fields in declaration order), in 16 hex
/// digits. Stable across runs and machines (the std hasher is not), so it keys the area cache
/// and tells a result of an edited spec from the old one.
pub fn spec_hash(s: &Spec) -> String {
    fnv_hex(serde_json::to_string(s).unwrap_or_default().as_bytes())
}

/// 64-bit FNV-1a of `bytes`, in 16 hex digits.
pub fn fnv_hex(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn def(json: &str) -> VariantDef {
        serde_json::from_str(json).unwrap()
    }

    #[test]
    fn field_edits_reach_the_spec_and_are_validated() {
        let base = Spec::builtin();
        let s = apply(
            &base,
            &def(r#"{"id":"q","set":{"timing.span_queue":8,"bus.fifo_depth":64}}"#),
            "x",
        )
        .unwrap();
        assert_eq!((s.timing.span_queue, s.bus.fifo_depth), (8, 64));
        assert_ne!(spec_hash(&s), spec_hash(&base));
        assert_eq!(
            spec_hash(&base),
            spec_hash(&Spec::builtin()),
            "the hash is stable"
        );
        // An array element by name.
        let s = apply(
            &base,
            &def(r#"{"id":"a","set":{"timing.adders":6,"modes.cubic2.code":6}}"#),
            "x",
        )
        .unwrap();
        assert_eq!(s.modes.iter().find(|m| m.name == "cubic2").unwrap().code, 6);
        let e = apply(
            &base,
            &def(r#"{"id":"z","set":{"timing.span_queue":0}}"#),
            "p/z",
        )
        .unwrap_err();
        assert_eq!(
            e,
            "p/z: field `timing.span_queue`: expected 1 to 64 spans, got 0"
        );
        let e = apply(
            &base,
            &def(r#"{"id":"z","set":{"timing.nope.x":1}}"#),
            "p/z",
        )
        .unwrap_err();
        assert_eq!(e, "p/z: set timing.nope.x: the spec has no `timing.nope`");
        let e = apply(&base, &def(r#"{"id":"z","set":{"timing.spanq":1}}"#), "p/z").unwrap_err();
        assert!(e.contains("unknown field `spanq`"), "{e}");
    }

    #[test]
    fn frac_edits_go_through_the_spec_edit() {
        let base = Spec::builtin();
        let s = apply(&base, &def(r#"{"id":"d","frac":{"d":30}}"#), "x").unwrap();
        assert_eq!(s.channels.d.frac, 30);
        assert_eq!(s.loads.d, with_frac(&base, Group::D, 30).unwrap().loads.d);
        assert!(group("q").is_none());
        assert_eq!(group("depth"), Some(Group::Depth));
    }
}
