//! Every built-in scene loads, has triangles, fits in its frame and has no dropped triangles.

use shadelsi_scene::{builtin, builtin_json, builtin_list, resolve, ScreenScene, DEFAULT_SCENE};

/// Spans, pixels and pixels covered more than once, over every triangle (pixel centres inside
/// or on an edge, clipped to the frame). An estimate of what the rasteriser produces, good
/// enough for statistics.
fn span_stats(s: &ScreenScene) -> (usize, usize, usize) {
    let (mut spans, mut pixels) = (0, 0);
    let mut cover = vec![0u8; (s.width * s.height) as usize];
    for m in &s.meshes {
        for t in &m.triangles {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            let area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
            if area == 0.0 {
                continue;
            }
            let e = |p: [f64; 3], q: [f64; 3], x: f64, y: f64| {
                ((q[0] - p[0]) * (y - p[1]) - (q[1] - p[1]) * (x - p[0])) * area.signum()
            };
            let y0 = a[1].min(b[1]).min(c[1]).floor().max(0.0) as u32;
            let y1 = (a[1].max(b[1]).max(c[1]).ceil() as u32).min(s.height);
            let x0 = a[0].min(b[0]).min(c[0]).floor().max(0.0) as u32;
            let x1 = (a[0].max(b[0]).max(c[0]).ceil() as u32).min(s.width);
            for j in y0..y1 {
                let y = j as f64 + 0.5;
                let mut n = 0;
                for i in x0..x1 {
                    let x = i as f64 + 0.5;
                    if e(a, b, x, y) >= 0.0 && e(b, c, x, y) >= 0.0 && e(c, a, x, y) >= 0.0 {
                        n += 1;
                        let k = (j * s.width + i) as usize;
                        cover[k] = cover[k].saturating_add(1);
                    }
                }
                if n > 0 {
                    spans += 1;
                    pixels += n;
                }
            }
        }
    }
    (spans, pixels, cover.iter().filter(|&&c| c > 1).count())
}

#[test]
fn every_builtin_loads_and_fits() {
    assert!(builtin_list().len() >= 6);
    assert!(builtin(DEFAULT_SCENE).is_some());
    for (name, desc) in builtin_list() {
        assert!(!desc.is_empty());
        assert!(builtin_json(name).is_some());
        let s = builtin(name).unwrap_or_else(|| {
            panic!(
                "built-in {name} does not load: {}",
                shadelsi_scene::parse(builtin_json(name).unwrap(), name, ".".as_ref()).unwrap_err()
            )
        });
        assert_eq!(s.name, name);
        assert!(s.triangle_count() > 0, "{name} has no triangles");
        assert!(
            (128..=256).contains(&s.width) || name == "triangle",
            "{name} width"
        );
        for m in &s.meshes {
            assert_eq!(m.positions.len(), m.normals.len());
            assert!(m.material < s.materials.len());
            for p in &m.positions {
                assert!(
                    p[0] >= 0.0 && p[0] <= s.width as f64 && p[1] >= 0.0 && p[1] <= s.height as f64,
                    "{name}: vertex {p:?} outside the {}x{} frame",
                    s.width,
                    s.height
                );
                assert!((0.0..=1.0).contains(&p[2]), "{name}: depth {}", p[2]);
            }
            for n in &m.normals {
                let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                assert!((l - 1.0).abs() < 1e-12);
            }
            for t in &m.triangles {
                assert!(t.iter().all(|&i| (i as usize) < m.positions.len()));
            }
        }
        for w in &s.warnings {
            assert!(
                !w.contains("near plane") && !w.contains("far plane") && !w.contains("outside"),
                "{name}: {w}"
            );
        }
        // Same through resolve().
        assert_eq!(resolve(name).unwrap(), s);
        let (spans, pixels, _) = span_stats(&s);
        println!(
            "{name:14} {}x{} triangles {} spans {spans} pixels {pixels} avg span {:.1}",
            s.width,
            s.height,
            s.triangle_count(),
            pixels as f64 / spans as f64
        );
    }
}

/// Objects are big in frame, so that spans are long (setup cost is per span). The floors are
/// what the scenes give today: a smooth sphere or torus in a 256x192 frame cannot reach 16.
#[test]
fn builtin_spans_are_long() {
    for (name, floor) in [
        ("default", 10.5),
        ("coarse", 16.0),
        ("torus", 11.0),
        ("matte", 16.0),
        ("two-materials", 13.0),
    ] {
        let s = builtin(name).unwrap();
        let (spans, pixels, _) = span_stats(&s);
        let avg = pixels as f64 / spans as f64;
        assert!(avg >= floor, "{name}: average span {avg:.1} pixels");
    }
}

/// The torus hides part of itself and the two spheres overlap: the depth test has work.
#[test]
fn torus_and_two_materials_overlap_in_depth() {
    for name in ["torus", "two-materials"] {
        let (_, _, overlapped) = span_stats(&builtin(name).unwrap());
        assert!(
            overlapped > 100,
            "{name}: {overlapped} pixels covered twice"
        );
    }
}

#[test]
fn matte_has_no_specular_and_two_materials_differ() {
    let m = builtin("matte").unwrap();
    assert!(m
        .meshes
        .iter()
        .all(|x| m.materials[x.material].specular == 0.0));
    let t = builtin("two-materials").unwrap();
    assert_eq!(t.meshes.len(), 2);
    let (a, b) = (
        &t.materials[t.meshes[0].material],
        &t.materials[t.meshes[1].material],
    );
    assert_ne!(a.shininess, b.shininess);
}
