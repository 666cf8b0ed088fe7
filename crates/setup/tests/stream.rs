//! The whole command stream of `setup`, rebuilt here command by command from the public
//! pieces (mode choice, tables, channel polynomials, quantised differences, the encoder) in
//! the plainest way: the parallel, chunked setup must produce exactly these words.

use shadelsi_raster::Coverage;
use shadelsi_scene::ScreenScene;
use shadelsi_setup::adaptive;
use shadelsi_setup::{
    ambient_value, choose_mode, power_table, prepare, quantized_differences, setup,
    triangle_channels, Encoder, Method, SetupOptions,
};
use shadelsi_spec::Spec;

fn reference_stream(spec: &Spec, scene: &ScreenScene, method: Method) -> Vec<u64> {
    let modes = spec.modes();
    let ops = &spec.opcodes;
    let grads = prepare(scene, method);
    let mut e = Encoder::new(spec);
    e.header_xy(ops.frame, scene.width, scene.height);
    let mut meshes: Vec<usize> = (0..scene.meshes.len()).collect();
    meshes.sort_by_key(|&m| scene.meshes[m].material);
    let tables: Vec<Vec<u32>> = scene
        .materials
        .iter()
        .map(|m| power_table(spec, m))
        .collect();
    let (mut cur_mat, mut cur_table, mut cur_mode) = (None, None::<&Vec<u32>>, None);
    // kai-adaptive: each triangle's mode and channels from its plan.
    let plan = match method {
        Method::KaiAdaptive(b) => Some(adaptive::plan(spec, scene, b).expect("plan")),
        _ => None,
    };
    for mi in meshes {
        let mesh = &scene.meshes[mi];
        let mat = &scene.materials[mesh.material];
        let by = if plan.is_some() {
            Method::KaiCubic
        } else {
            method
        };
        let material_mode = choose_mode(&modes, by, mat).expect("mode");
        for t in 0..mesh.triangles.len() {
            let p = mesh.triangles[t].map(|i| mesh.positions[i as usize]);
            let Ok(cov) = Coverage::new(p.map(|v| [v[0], v[1]])) else {
                continue;
            };
            let (mode, ch) = match &plan {
                Some(p) => match p.choice(mi, t) {
                    Some(c) => (&modes[c.mode], c.channels.clone()),
                    None => continue,
                },
                None => {
                    match triangle_channels(scene, &grads, method, spec.output.full_scale(), mi, t)
                    {
                        Some(ch) => (material_mode, ch),
                        None => continue,
                    }
                }
            };
            let spans = cov.spans(scene.width, scene.height);
            if spans.is_empty() {
                continue;
            }
            if cur_mat != Some(mesh.material) {
                let f = spec.output.ambient_fixed();
                e.header(
                    ops.ambient,
                    &[(u64::from(ambient_value(spec, mat)), f.width)],
                );
                cur_mat = Some(mesh.material);
            }
            let table = &tables[mesh.material];
            if mode.specular_table && cur_table != Some(table) {
                e.power_table(table);
                cur_table = Some(table);
            }
            if cur_mode != Some(mode.code) {
                e.header(ops.mode, &[(u64::from(mode.code), spec.bus.mode_bits)]);
                cur_mode = Some(mode.code);
            }
            let poly = |chan: u8| {
                if chan == 0 {
                    Some(&ch.d)
                } else {
                    ch.s.as_ref()
                }
            };
            // TRI: dz, then the leading difference k! c[k][0] of each triangle register.
            e.header(ops.tri, &[]);
            let ldz = spec.load_dz();
            e.value(ldz.quantize(ch.z.c[1][0]), ldz.carried.width);
            for r in &mode.tri_regs {
                let k = r.idx as usize;
                let fact = (1..=k).product::<usize>() as f64;
                let v = poly(r.chan).map_or(0.0, |p| fact * p.c[k][0]);
                let ld = spec.load_of(*r);
                e.value(ld.quantize(v), ld.carried.width);
            }
            // SPAN, or SPAN_NEXT for a span on the row below this triangle's last span.
            let mut last_y = None;
            for s in spans {
                let mut x = s.x0;
                while x <= s.x1 {
                    let last = (x + spec.frame.max_span - 1).min(s.x1);
                    let count = (u64::from(last - x + 1), spec.frame.count_bits);
                    if last_y == Some(s.y.wrapping_sub(1)) {
                        e.header(
                            ops.span_next,
                            &[(u64::from(x), spec.frame.coord_bits), count],
                        );
                    } else {
                        e.header_xy(ops.span, x, s.y);
                        e.header(0, &[count]);
                    }
                    last_y = Some(s.y);
                    let lz = spec.load_z();
                    let z = ch.z.eval(f64::from(x) + 0.5, f64::from(s.y) + 0.5);
                    e.value(lz.quantize(z), lz.carried.width);
                    for r in &mode.span_regs {
                        let ld = spec.load_of(*r);
                        // The register value back to the carried bits (its low bits are 0).
                        let q = poly(r.chan).map_or(0, |p| {
                            quantized_differences(spec, r.chan, p, s.y, x)[r.idx as usize]
                                >> ld.shift
                        });
                        e.value(q, ld.carried.width);
                    }
                    x = last + 1;
                }
            }
        }
    }
    e.into_words()
}

#[test]
fn setup_words_equal_the_plain_reference_encoding() {
    let spec = Spec::builtin();
    for (name, _) in shadelsi_scene::builtin_list() {
        let scene = shadelsi_scene::builtin(name).expect("built-in scene");
        for method in Method::ALL {
            let s = setup(&spec, &scene, method, SetupOptions::default()).expect("setup");
            let want = reference_stream(&spec, &scene, method);
            assert_eq!(s.words.len(), want.len(), "{name} {method}: word count");
            if let Some(i) = s.words.iter().zip(&want).position(|(a, b)| a != b) {
                panic!(
                    "{name} {method}: word {i} is {:08x}, want {:08x}",
                    s.words[i], want[i]
                );
            }
            assert_eq!(s.stats.words, want.len());
        }
    }
    // A stress mesh big enough for many parallel chunks.
    let scene = shadelsi_scene::stress_scene(3000, 1000, 300);
    for method in [Method::KaiCubic, Method::Gouraud] {
        let s = setup(&spec, &scene, method, SetupOptions::default()).expect("setup");
        assert_eq!(
            s.words,
            reference_stream(&spec, &scene, method),
            "stress {method}"
        );
    }
    // Spans longer than max_span (re-seeded in pieces).
    let mut scene = shadelsi_scene::builtin("triangle").expect("triangle scene");
    scene.width = 4000;
    scene.height = 30;
    let mesh = &mut scene.meshes[0];
    mesh.positions = vec![[1.0, 1.0, 0.5], [3999.0, 3.0, 0.4], [20.0, 29.0, 0.6]];
    for method in Method::ALL {
        let s = setup(&spec, &scene, method, SetupOptions::default()).expect("setup");
        assert!(s.stats.reseeded > 0, "no span passed max_span");
        assert_eq!(
            s.words,
            reference_stream(&spec, &scene, method),
            "long {method}"
        );
    }
    // Off-screen and degenerate triangles between visible ones, and two materials whose
    // power tables are equal (the table loads once; AMBIENT still changes).
    let mut scene = shadelsi_scene::builtin("triangle").expect("triangle scene");
    let mut mesh = scene.meshes[0].clone();
    let base = mesh.positions.clone();
    let shifted = |dx: f64, dy: f64| base.iter().map(move |p| [p[0] + dx, p[1] + dy, p[2]]);
    mesh.positions = shifted(0.0, 0.0)
        .chain(shifted(500.0, 0.0))
        .chain(shifted(-10.0, -40.0))
        .collect();
    mesh.normals = [
        mesh.normals.clone(),
        mesh.normals.clone(),
        mesh.normals.clone(),
    ]
    .concat();
    mesh.triangles = vec![[3, 4, 5], [0, 1, 2], [0, 0, 1], [6, 7, 8], [0, 2, 1]];
    let mut second = mesh.clone();
    second.material = 1;
    let mut m1 = scene.materials[0].clone();
    m1.ambient += 0.05;
    scene.materials.push(m1);
    scene.meshes = vec![mesh, second];
    for method in Method::ALL {
        let s = setup(&spec, &scene, method, SetupOptions::default()).expect("setup");
        assert_eq!(
            s.words,
            reference_stream(&spec, &scene, method),
            "mixed {method}"
        );
        assert_eq!(s.stats.degenerate, 2, "{method}: {:?}", s.warnings);
        // (kai-adaptive may pick no table mode at all.)
        if method != Method::Gouraud && !matches!(method, Method::KaiAdaptive(_)) {
            assert_eq!(s.stats.table_loads, 1, "{method}");
            // TABLE for entry 0, then two entries a TABLE_PAIR.
            assert_eq!(
                s.stats.table_words,
                1 + (spec.output.table_len() - 1).div_ceil(2),
                "{method}"
            );
        }
    }
}
