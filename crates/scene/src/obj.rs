//! Wavefront OBJ meshes, read with tobj: triangulated, one index for position and normal,
//! all models of the file merged into one mesh.

use std::io::Cursor;
use std::path::Path;

use crate::error::SceneError;
use crate::format::ObjDef;
use crate::math::{normalize, V3};
use crate::normals::crease_split;
use crate::shapes::{smooth_normals, WorldMesh};

/// Load the OBJ of a mesh. `field` is the mesh's `obj` field path; returns the mesh in object
/// space and warnings.
pub(crate) fn load(
    file: &str,
    field: &str,
    base_dir: &Path,
    def: &ObjDef,
    max_bytes: u64,
) -> Result<(WorldMesh, Vec<String>), SceneError> {
    let path_field = format!("{field}.path");
    let full = base_dir.join(&def.path);
    let bytes = crate::limits::read_regular(&full, max_bytes).map_err(|e| {
        SceneError::field_err(
            file,
            &path_field,
            format!(
                "cannot read `{}`: {e} (looked for `{}`)",
                def.path,
                full.display()
            ),
        )
    })?;
    let bad =
        |msg: String| SceneError::field_err(file, &path_field, format!("`{}`: {msg}", def.path));
    face_indices_in_range(&bytes).map_err(bad)?;
    // `..Default::default()` stays: tobj features enabled elsewhere in the workspace add fields.
    #[allow(clippy::needless_update)]
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let loaded = std::panic::catch_unwind(|| {
        let mut reader = Cursor::new(&bytes[..]);
        tobj::load_obj_buf(&mut reader, &options, |_| {
            Err(tobj::LoadError::OpenFileFailed)
        })
    })
    .map_err(|_| bad("the OBJ reader failed on this file".to_string()))?;
    let (models, _materials) = loaded.map_err(|e| bad(format!("not a valid OBJ file: {e}")))?;

    let mut mesh = WorldMesh::default();
    let mut file_normals: Vec<Option<V3>> = Vec::new();
    let mut warnings = Vec::new();
    let (mut any_normals, mut missing, mut zero) = (false, 0usize, 0usize);
    for model in &models {
        let m = &model.mesh;
        let offset = mesh.positions.len();
        let nv = m.positions.len() / 3;
        let has_normals = m.normals.len() == m.positions.len();
        any_normals |= has_normals;
        if !has_normals && !m.normals.is_empty() {
            // tobj then lists the normals of some vertices only, so none can be matched up.
            warnings.push(format!(
                "`{}`: model `{}` has normals on only some faces ({} of {nv} vertices); \
                 recomputed smooth normals for all of its vertices",
                def.path,
                model.name,
                m.normals.len() / 3
            ));
        }
        for k in 0..nv {
            let p = [
                m.positions[3 * k] as f64,
                m.positions[3 * k + 1] as f64,
                m.positions[3 * k + 2] as f64,
            ];
            if p.iter().any(|c| !c.is_finite()) {
                return Err(bad(format!(
                    "model `{}`: vertex {} has a NaN or infinite coordinate",
                    model.name,
                    k + 1
                )));
            }
            mesh.positions.push(p);
            let n = if has_normals {
                let n = normalize([
                    m.normals[3 * k] as f64,
                    m.normals[3 * k + 1] as f64,
                    m.normals[3 * k + 2] as f64,
                ]);
                zero += n.is_none() as usize;
                n
            } else {
                missing += 1;
                None
            };
            file_normals.push(n);
        }
        for t in m.indices.chunks_exact(3) {
            if t.iter().any(|&i| i as usize >= nv) {
                return Err(bad(format!(
                    "model `{}`: a face refers to a missing vertex",
                    model.name
                )));
            }
            mesh.triangles
                .push([t[0], t[1], t[2]].map(|i| (i as usize + offset) as u32));
        }
    }
    if mesh.triangles.is_empty() {
        return Err(bad("the file has no faces".to_string()));
    }
    if mesh.positions.len() > u32::MAX as usize / 2 {
        return Err(bad("too many vertices".to_string()));
    }

    let normals = match def.crease_angle_deg {
        Some(deg) => {
            let ok = deg.is_finite() && (0.0..=180.0).contains(&deg);
            if !ok {
                return Err(SceneError::field_err(
                    file,
                    format!("{field}.crease_angle_deg"),
                    format!("must be 0..=180 degrees, got {deg}"),
                ));
            }
            let split = crease_split(&mesh.positions, &mesh.triangles, deg);
            mesh.positions = split.positions;
            mesh.triangles = split.triangles;
            split.normals
        }
        None => file_or_smooth(
            def,
            &mesh,
            &file_normals,
            any_normals,
            missing,
            zero,
            &mut warnings,
        ),
    };
    // A vertex with no usable normal is only in degenerate triangles: drop those.
    let before = mesh.triangles.len();
    mesh.triangles
        .retain(|t| t.iter().all(|&i| normals[i as usize].is_some()));
    let dropped = before - mesh.triangles.len();
    mesh.degenerate = dropped;
    if dropped > 0 {
        warnings.push(format!(
            "dropped {dropped} degenerate triangles (no normal can be computed)"
        ));
    }
    mesh.normals = normals
        .into_iter()
        .map(|n| n.unwrap_or([0.0, 0.0, 1.0]))
        .collect();
    Ok((mesh, warnings))
}

/// Refuse a face index that names no element, with its line: 0 (OBJ counts from 1), a
/// positive one past the file's elements of its kind, a negative (relative) one before the
/// first element of its kind so far. tobj refuses a bad vertex index without a line, and
/// multiplies a texture or normal index unchecked (tobj 4.0.5 `lib.rs` 852, 860; a relative
/// index before the first becomes a huge one): in release a wrapped index names another
/// element (a wrong normal, accepted), with overflow checks it panics. Found by the fuzz
/// harness (`fuzz/regressions/obj/`). Lines and tokens split as tobj splits them.
fn face_indices_in_range(bytes: &[u8]) -> Result<(), String> {
    const KINDS: [&str; 3] = ["vertices", "texture coordinates", "normals"];
    let lines = || {
        bytes
            .split(|&b| b == b'\n')
            .map(|l| std::str::from_utf8(l).unwrap_or(""))
    };
    // The kind a line defines: 0 vertex, 1 texture coordinate, 2 normal.
    let kind = |line: &str| match line.split_whitespace().next() {
        Some("v") => Some(0),
        Some("vt") => Some(1),
        Some("vn") => Some(2),
        _ => None,
    };
    let mut total = [0u64; 3];
    for k in lines().filter_map(kind) {
        total[k] += 1;
    }
    // Elements so far, in the order of a face's index.
    let mut seen = [0u64; 3];
    for (n, line) in lines().enumerate() {
        if let Some(k) = kind(line) {
            seen[k] += 1;
            continue;
        }
        let mut words = line.split_whitespace();
        if !matches!(words.next(), Some("f" | "l")) {
            continue;
        }
        for w in words {
            for (k, i) in w.split('/').enumerate().take(3) {
                let Ok(i) = i.parse::<i64>() else { continue };
                let why = match i {
                    0 => Some("OBJ indices count from 1".to_string()),
                    i if i < 0 && i.unsigned_abs() > seen[k] => {
                        Some(format!("{} {} before this line", seen[k], KINDS[k]))
                    }
                    i if i > 0 && i.unsigned_abs() > total[k] => {
                        Some(format!("{} {} in the file", total[k], KINDS[k]))
                    }
                    _ => None,
                };
                if let Some(why) = why {
                    return Err(format!(
                        "line {}: face index `{w}` out of range ({why})",
                        n + 1
                    ));
                }
            }
        }
    }
    Ok(())
}

/// The file's normals where it has them, computed smooth normals elsewhere (or everywhere
/// with `smooth_normals`), with warnings naming the file.
fn file_or_smooth(
    def: &ObjDef,
    mesh: &WorldMesh,
    file_normals: &[Option<V3>],
    any_normals: bool,
    missing: usize,
    zero: usize,
    warnings: &mut Vec<String>,
) -> Vec<Option<V3>> {
    let computed = smooth_normals(&mesh.positions, &mesh.triangles);
    if def.smooth_normals || !any_normals {
        computed
    } else {
        if missing > 0 {
            warnings.push(format!(
                "`{}`: {missing} vertices have no normal in the file; computed smooth normals \
                 for them",
                def.path
            ));
        }
        if zero > 0 {
            warnings.push(format!(
                "`{}`: {zero} zero-length normals in the file replaced by computed ones",
                def.path
            ));
        }
        file_normals
            .iter()
            .zip(&computed)
            .map(|(f, c)| f.or(*c))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::face_indices_in_range;

    #[test]
    fn a_face_index_past_the_file_is_refused() {
        let ok = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 -1/-1/-1\n";
        assert_eq!(face_indices_in_range(ok), Ok(()));
        // The fuzz finding: a texture index whose double overflows (tobj 4.0.5 line 852).
        let vt = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/9223372036854775807 2/1 3/1\n";
        assert_eq!(
            face_indices_in_range(vt),
            Err(
                "line 5: face index `1/9223372036854775807` out of range (1 texture \
                 coordinates in the file)"
                    .to_string()
            )
        );
        let vn = b"v 0 0 0\nf 1//6148914691236517206 1 1";
        assert!(face_indices_in_range(vn).is_err());
        let negative = b"v 0 0 0\nf -3 1 1";
        assert!(face_indices_in_range(negative).is_err());
        // A relative normal index before the first normal (tobj 4.0.5 line 860).
        let before = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//-2 3//1\n";
        assert!(face_indices_in_range(before).is_err());
        assert_eq!(
            face_indices_in_range(b"v 0 0 0\nvn 0 0 1\nf -1//-1 1//1 1//1"),
            Ok(())
        );
        // A vertex index past the vertices, after a comment and a blank line (tobj said
        // "face vertex index out of bounds", with no line), and index 0.
        let past = b"# a comment\n\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n";
        assert_eq!(
            face_indices_in_range(past),
            Err("line 6: face index `7` out of range (3 vertices in the file)".to_string())
        );
        assert_eq!(
            face_indices_in_range(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"),
            Err("line 4: face index `0` out of range (OBJ indices count from 1)".to_string())
        );
        assert_eq!(
            face_indices_in_range(b"v 0 0 0\nv 1 0 0\nf -3 1 2\n"),
            Err("line 3: face index `-3` out of range (2 vertices before this line)".to_string())
        );
    }

    #[test]
    fn the_loader_refuses_it_with_the_line() {
        // Through the scene parser: in release tobj would wrap the index instead.
        let dir = std::env::temp_dir().join(format!("shadelsi-obj-index-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 1 0\n\
                   f 1//6148914691236517207 2//1 3//1\n";
        std::fs::write(dir.join("m.obj"), obj).unwrap();
        let scene = r#"{"width": 8, "height": 8, "light": {"direction": [0, 0, 1]},
                        "meshes": [{"obj": {"path": "m.obj"}}]}"#;
        let e = crate::parse(scene, "s.json", &dir)
            .map(|_| ())
            .unwrap_err()
            .to_string();
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(
            e.contains("line 6: face index `1//6148914691236517207` out of range"),
            "{e}"
        );
    }
}
