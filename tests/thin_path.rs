//! One triangle end to end: setup, model, and a direct float evaluation of the same method.

use shadelsi_scene::{halfway, math::normalize, Material, ScreenMesh, ScreenScene};
use shadelsi_setup::{triangle_channels, Method};
use shadelsi_spec::Spec;
use shadelsi_suite::simulate;

fn raw_example() -> ScreenScene {
    let light = normalize([0.3, -0.4, 0.87]).unwrap();
    let n = |v: [f64; 3]| normalize(v).unwrap();
    ScreenScene {
        name: "triangle".into(),
        width: 64,
        height: 48,
        light,
        halfway: halfway(light),
        materials: vec![Material {
            ambient: 0.1,
            diffuse: 0.7,
            specular: 0.5,
            shininess: 20.0,
            ramp: None,
        }],
        meshes: vec![ScreenMesh {
            positions: vec![[4.0, 3.5, 0.5], [60.0, 10.0, 0.5], [20.0, 44.0, 0.5]],
            normals: vec![n([0.0, 0.0, 1.0]), n([0.5, 0.0, 0.866]), n([0.0, 0.6, 0.8])],
            triangles: vec![[0, 1, 2]],
            material: 0,
        }],
        warnings: vec![],
        notes: vec![],
    }
}

#[test]
fn model_matches_float_evaluation_within_one_lsb() {
    let spec = Spec::builtin();
    let scene = raw_example();
    let m = &scene.materials[0];
    for method in Method::ALL {
        let (s, r, fb) = simulate(&spec, &scene, method);
        assert_eq!(r.status.errors, 0, "{method}: {}", r.status.describe());
        let grads = shadelsi_setup::prepare(&scene, method);
        let ch = triangle_channels(&scene, &grads, method, spec.output.full_scale(), 0, 0).unwrap();
        let cov = shadelsi_raster::Coverage::new([[4.0, 3.5], [60.0, 10.0], [20.0, 44.0]]).unwrap();
        let mut covered = 0;
        let mut worst = 0i32;
        for j in 0..48 {
            for i in 0..64 {
                let px = fb[j * 64 + i] as i32;
                if !cov.covers(i as i64, j as i64) {
                    assert_eq!(px, 0, "{method}: background at ({i},{j})");
                    continue;
                }
                covered += 1;
                let (x, y) = (i as f64 + 0.5, j as f64 + 0.5);
                let d = ch.d.eval(x, y).max(0.0);
                let sp = ch.s.map_or(0.0, |s| {
                    m.specular * 255.0 * s.eval(x, y).clamp(0.0, 1.0).powf(m.shininess)
                });
                let want = (255.0 * m.ambient + d + sp).clamp(0.0, 255.0).round() as i32;
                worst = worst.max((px - want).abs());
            }
        }
        assert_eq!(covered as u64, r.counters.pixels, "{method}");
        assert_eq!(s.stats.pixels, r.counters.pixels);
        eprintln!(
            "{method}: worst {worst} covered {covered} clocks {} words {}",
            r.counters.clocks,
            s.words.len()
        );
        assert!(worst <= 1, "{method}: worst error {worst} LSB");
    }
}

#[test]
fn the_setups_table_load_leaves_the_chips_table_equal_to_the_power_table() {
    use shadelsi_hw::{run, Chip, NoProbe};
    use shadelsi_setup::{power_table, Encoder};
    // The built-in table (4,097 entries: TABLE, then 2,048 pairs), and the first 2 and 4
    // entries, whose odd last entry goes as a second TABLE (no legal spec has such a table:
    // 2^t + 1 is odd).
    let spec = Spec::builtin();
    let mat = Material {
        ambient: 0.1,
        diffuse: 0.7,
        specular: 0.5,
        shininess: 12.0,
        ramp: None,
    };
    let table = power_table(&spec, &mat);
    assert_eq!(table.len(), spec.output.table_len());
    for t in [&table[..], &table[..2], &table[..4]] {
        let mut e = Encoder::new(&spec);
        e.power_table(t);
        let words = e.into_words();
        assert_eq!(words.len(), 1 + (t.len() - 1).div_ceil(2));
        let mut chip = Chip::new(&spec, 1, 1);
        let r = run(&mut chip, &words, &mut NoProbe, None);
        assert_eq!(r.status.errors, 0, "{}", r.status.describe());
        assert_eq!(&chip.power_table()[..t.len()], t);
        assert!(chip.power_table()[t.len()..].iter().all(|&v| v == 0));
        // One word a clock: word i is taken in clock i and decoded in clock i + 1.
        assert_eq!(r.counters.clocks, words.len() as u64 + 1);
    }
}
