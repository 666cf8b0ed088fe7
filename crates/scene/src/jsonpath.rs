//! A small JSON scanner that tracks the field path, used to name the field of a number that
//! does not fit a 64-bit float (like `1e999`), and the field at the line and column of any
//! error serde_json reports (it gives only the line and column; the format promises a field).

/// A number that overflows f64, with where it is.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct BadNumber {
    /// Field path, like `meshes[0].screen_triangles.positions[2][1]`.
    pub path: String,
    /// The number as written.
    pub text: String,
    pub line: usize,
    pub column: usize,
}

enum Seg {
    Key(Option<String>),
    Index(usize),
}

fn path_of(stack: &[Seg]) -> String {
    let mut s = String::new();
    for seg in stack {
        match seg {
            Seg::Key(Some(k)) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Seg::Key(None) => {}
            Seg::Index(i) => {
                s.push('[');
                s.push_str(&i.to_string());
                s.push(']');
            }
        }
    }
    s
}

/// The first number in `text` that parses to an infinite f64, or None (also None when the
/// text stops being JSON before one is found; serde_json reports that).
pub(crate) fn first_nonfinite_number(text: &str) -> Option<BadNumber> {
    match scan(text, usize::MAX)? {
        Found::Bad(b) => Some(b),
        Found::At(_) => None,
    }
}

/// The field path at serde_json's `line` and `column` of an error (its column counts the
/// bytes read on the line, so the place is just after them), or None when the text is not
/// JSON before it or the place is at the top level.
pub(crate) fn path_at(text: &str, line: usize, column: usize) -> Option<String> {
    let line_start = if line <= 1 {
        0
    } else {
        text.match_indices('\n').nth(line - 2)?.0 + 1
    };
    let stop = line_start + column;
    match scan(text, stop)? {
        Found::At(p) if !p.is_empty() => Some(p),
        _ => None,
    }
}

enum Found {
    Bad(BadNumber),
    /// The path at the stop offset.
    At(String),
}

/// Walk `text` to byte offset `stop` (the path there), or to the first non-finite number.
fn scan(text: &str, stop: usize) -> Option<Found> {
    let b = text.as_bytes();
    let mut stack: Vec<Seg> = Vec::new();
    let mut expect_key = false;
    let mut i = 0;
    let mut line = 1;
    let mut line_start = 0;
    while i < b.len() {
        if i >= stop {
            return Some(Found::At(path_of(&stack)));
        }
        let c = b[i];
        match c {
            b'\n' => {
                line += 1;
                i += 1;
                line_start = i;
            }
            b' ' | b'\t' | b'\r' | b':' => {
                if c == b':' {
                    expect_key = false;
                }
                i += 1;
            }
            b'{' => {
                stack.push(Seg::Key(None));
                expect_key = true;
                i += 1;
            }
            b'[' => {
                stack.push(Seg::Index(0));
                expect_key = false;
                i += 1;
            }
            b'}' | b']' => {
                stack.pop()?;
                expect_key = false;
                i += 1;
            }
            b',' => {
                match stack.last_mut()? {
                    Seg::Index(n) => *n += 1,
                    Seg::Key(k) => {
                        *k = None;
                        expect_key = true;
                    }
                }
                i += 1;
            }
            b'"' => {
                let start = i;
                i += 1;
                loop {
                    match b.get(i)? {
                        b'\\' => i += 2,
                        b'"' => break,
                        b'\n' => return None,
                        _ => i += 1,
                    }
                }
                i += 1;
                if expect_key {
                    let raw = text.get(start..i)?;
                    let key = serde_json::from_str::<String>(raw)
                        .unwrap_or_else(|_| raw.trim_matches('"').to_string());
                    if let Some(Seg::Key(k)) = stack.last_mut() {
                        *k = Some(key);
                    }
                    expect_key = false;
                }
            }
            b'-' | b'0'..=b'9' => {
                let start = i;
                while i < b.len() && matches!(b[i], b'-' | b'+' | b'.' | b'e' | b'E' | b'0'..=b'9')
                {
                    i += 1;
                }
                let tok = text.get(start..i)?;
                if let Ok(v) = tok.parse::<f64>() {
                    if !v.is_finite() {
                        return Some(Found::Bad(BadNumber {
                            path: path_of(&stack),
                            text: tok.to_string(),
                            line,
                            column: text.get(line_start..start)?.chars().count() + 1,
                        }));
                    }
                }
            }
            b't' | b'f' | b'n' => {
                while i < b.len() && b[i].is_ascii_alphabetic() {
                    i += 1;
                }
            }
            _ => return None,
        }
    }
    (stop != usize::MAX).then(|| Found::At(path_of(&stack)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_paths() {
        let t = "{\"a\": [1, 2, {\"b\": [[0, 1e999]]}]}";
        let bad = first_nonfinite_number(t).unwrap();
        assert_eq!(bad.path, "a[2].b[0][1]");
        assert_eq!(bad.text, "1e999");
        assert_eq!((bad.line, bad.column), (1, 25));
        let t = "{\"x\": {\"y\": \"s,[\"}, \"z\": [true, null, -1e400]}";
        assert_eq!(first_nonfinite_number(t).unwrap().path, "z[2]");
        assert_eq!(first_nonfinite_number("{\"a\": 1e300}"), None);
        assert_eq!(first_nonfinite_number("}}}]"), None);
        assert_eq!(first_nonfinite_number("{\"a\": \"unterminated"), None);
    }

    #[test]
    fn path_at_a_place() {
        let t = "{\"camera\": {\"perspective\": [1, 2]},\n \"meshes\": [{}, {\"torus\": 3}]}";
        assert_eq!(path_at(t, 1, 27).as_deref(), Some("camera.perspective"));
        assert_eq!(path_at(t, 2, 26).as_deref(), Some("meshes[1].torus"));
        assert_eq!(path_at(t, 1, 0), None);
    }
}
