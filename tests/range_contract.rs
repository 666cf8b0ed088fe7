//! The register-range contract (hw-spec/README.md) and the output's full scale, end to end:
//! on slivers with extreme normals every span the setup sends keeps each f register in range
//! (checked against the method's polynomials, independently of the setup's proof), and the
//! model equals the method in f64 within 1 LSB with identical coverage; with `pixel_bits`
//! below 8 the same holds.

use proptest::prelude::*;
use shadelsi_hw::{run, Chip, NoProbe};
use shadelsi_reference::compare::ImageDiff;
use shadelsi_reference::{render, RefMethod};
use shadelsi_scene::{halfway, math::normalize, Material, ScreenMesh, ScreenScene};
use shadelsi_setup::{setup, Method, Setup, SetupOptions};
use shadelsi_spec::{Fixed, RegId, Spec};

/// The model against the reference of the same method: the diff (coverage as `compare` counts
/// it) and the setup.
fn against_same(spec: &Spec, scene: &ScreenScene, method: Method) -> (ImageDiff, Setup) {
    let s = setup(spec, scene, method, SetupOptions::default()).expect("setup");
    let mut chip = Chip::new(spec, scene.width, scene.height);
    let r = run(&mut chip, &s.words, &mut NoProbe, None);
    assert_eq!(r.status.errors, 0, "{method}: {}", r.status.describe());
    let reference = render(scene, RefMethod::Same(method), spec);
    let (fb, zb) = (chip.frame_buffer(), chip.z_buffer());
    let covered: Vec<bool> = (0..fb.len())
        .map(|k| {
            fb[k] != 0
                || zb[k] != 0
                || (reference.covered[k] && reference.pixels[k] == 0 && reference.depth[k] == 0)
        })
        .collect();
    (ImageDiff::between(fb, &covered, &reference), s)
}

fn material() -> Material {
    Material {
        ambient: 0.08,
        diffuse: 0.65,
        specular: 0.5,
        shininess: 30.0,
        ramp: None,
    }
}

/// Cells of `CELL` pixels, one sliver each (no two triangles overlap, so depth plays no part).
const CELL: f64 = 48.0;
const COLS: usize = 4;

/// A sliver in cell `k`: a long edge from `a` at angle `ang` of length `len`, the third
/// vertex `w` pixels off it at fraction `t` along it; normals `n`.
#[derive(Debug, Clone)]
struct Sliver {
    a: [f64; 2],
    ang: f64,
    len: f64,
    t: f64,
    w: f64,
    n: [[f64; 3]; 3],
}

fn scene_of(slivers: &[Sliver]) -> ScreenScene {
    let light = normalize([-0.4, 0.5, 0.77]).unwrap();
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut triangles = Vec::new();
    for (k, s) in slivers.iter().enumerate() {
        let o = [(k % COLS) as f64 * CELL, (k / COLS) as f64 * CELL];
        let (c, sn) = (s.ang.cos(), s.ang.sin());
        let p0 = [o[0] + s.a[0], o[1] + s.a[1]];
        let p1 = [p0[0] + s.len * c, p0[1] + s.len * sn];
        let p2 = [
            p0[0] + s.t * s.len * c - s.w * sn,
            p0[1] + s.t * s.len * sn + s.w * c,
        ];
        let base = positions.len() as u32;
        for p in [p0, p1, p2] {
            positions.push([p[0], p[1], 0.5]);
        }
        for n in s.n {
            normals.push(normalize(n).unwrap_or([0.0, 0.0, 1.0]));
        }
        triangles.push([base, base + 1, base + 2]);
    }
    let rows = slivers.len().div_ceil(COLS).max(1);
    ScreenScene {
        name: "slivers".into(),
        width: (COLS as f64 * CELL) as u32,
        height: (rows as f64 * CELL) as u32,
        light,
        halfway: halfway(light),
        materials: vec![material()],
        meshes: vec![ScreenMesh {
            positions,
            normals,
            triangles,
            material: 0,
        }],
        warnings: vec![],
        notes: vec![],
    }
}

/// A normal of a silhouette: nearly in the screen plane (z small, either sign) or anywhere.
fn normal() -> impl Strategy<Value = [f64; 3]> {
    prop_oneof![
        (0.0f64..std::f64::consts::TAU, -0.15f64..0.3).prop_map(|(a, z)| [a.cos(), a.sin(), z]),
        (-1.0f64..1.0, -1.0f64..1.0, -0.2f64..1.0).prop_map(|(x, y, z)| [x, y, z]),
    ]
}

fn sliver() -> impl Strategy<Value = Sliver> {
    (
        (2.0f64..14.0, 2.0f64..14.0),
        0.0f64..std::f64::consts::TAU,
        6.0f64..30.0,
        0.0f64..1.0,
        prop_oneof![0.2f64..1.5, 1.5f64..4.0],
        [normal(), normal(), normal()],
    )
        .prop_map(|((x, y), ang, len, t, w, n)| Sliver {
            a: [x + 15.0, y + 15.0],
            ang,
            len,
            t,
            w,
            n,
        })
}

/// The accumulation bound of a span of `n` pixels for a channel of degree `deg`, in real units:
/// sum_j C(n - 1, j) half load LSBs (hw-spec/README.md).
fn accumulation(spec: &Spec, chan: u8, deg: usize, n: u32) -> f64 {
    let mut b = 1.0;
    let mut acc = 0.0;
    let l = f64::from(n - 1);
    for j in 0..=deg {
        if j > 0 {
            b = b * (l - (j - 1) as f64) / j as f64;
        }
        acc += b.max(0.0) * 0.5 * spec.load_of(RegId { chan, idx: j as u8 }).carried.lsb();
    }
    acc
}

/// Every span of the setup, stepped as the array steps it (modulo 2^W from the loaded register
/// values), against the method's polynomial at each pixel: within the accumulation bound (so
/// no register wrapped), or, on a single-pixel span, a clamped value where the polynomial is
/// outside the register's range. Returns how many such clamped pixels it saw.
fn check_registers(spec: &Spec, scene: &ScreenScene, method: Method) -> Result<usize, String> {
    let opts = SetupOptions {
        detail: true,
        skip_triangles: false,
    };
    let s = setup(spec, scene, method, opts).expect("setup");
    let mut clamped = 0;
    let modes = spec.modes();
    for t in &s.triangles {
        let mode = modes.iter().find(|m| m.name == t.mode).expect("mode");
        let deg = mode.degree as usize;
        for &chan in &mode.channels {
            let fmt: Fixed = if chan == 0 {
                spec.channels.d
            } else {
                spec.channels.s
            };
            let poly = if chan == 0 {
                &t.channels.d
            } else {
                t.channels.s.as_ref().expect("s channel")
            };
            let name = |idx: usize| {
                RegId {
                    chan,
                    idx: idx as u8,
                }
                .name()
            };
            let top = t
                .tri_values
                .iter()
                .find(|v| v.reg == name(deg))
                .expect("the top difference is a triangle register")
                .value;
            for sp in &t.spans {
                let mut r = [0i64; 4];
                for (idx, v) in r.iter_mut().enumerate().take(deg) {
                    *v = sp
                        .values
                        .iter()
                        .find(|v| v.reg == name(idx))
                        .expect("reg")
                        .value;
                }
                r[deg] = top;
                let n = sp.x_last - sp.x_first + 1;
                let bound = accumulation(spec, chan, deg, n) + 1e-9;
                let y = f64::from(sp.y) + 0.5;
                for k in 0..n {
                    let want = poly.eval(f64::from(sp.x_first + k) + 0.5, y);
                    let got = fmt.to_f64(r[0]);
                    let half = (2f64).powi(fmt.width as i32 - 1) * fmt.lsb();
                    let outside = want < -half || want >= half;
                    if n == 1 && outside {
                        let c = if chan == 0 {
                            spec.output.full_scale()
                        } else {
                            1.0
                        };
                        if got != want.clamp(0.0, c) {
                            return Err(format!(
                                "{}: clamped pixel ({}, {}) channel {chan}: {got} for {want}",
                                t.triangle, sp.x_first, sp.y
                            ));
                        }
                        clamped += 1;
                    } else if (got - want).abs() > bound {
                        return Err(format!(
                            "{method} triangle {} span y {} x {}..{} channel {chan} pixel {k}: register {got}, polynomial {want}",
                            t.triangle, sp.y, sp.x_first, sp.x_last
                        ));
                    }
                    for j in 0..deg {
                        r[j] = fmt.wrap(i128::from(r[j]) + i128::from(r[j + 1]));
                    }
                }
            }
        }
    }
    Ok(clamped)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn slivers_keep_every_register_in_range_and_the_model_within_one_lsb(
        slivers in prop::collection::vec(sliver(), 8),
    ) {
        let spec = Spec::builtin();
        let scene = scene_of(&slivers);
        for method in Method::ALL {
            if let Err(e) = check_registers(&spec, &scene, method) {
                return Err(TestCaseError::fail(e));
            }
            let (d, s) = against_same(&spec, &scene, method);
            prop_assert_eq!(d.coverage_mismatch, 0, "{}: coverage", method);
            prop_assert!(d.max_abs <= 1, "{}: max error {} LSB at {:?}; range {:?}",
                         method, d.max_abs, d.first_mismatch, s.stats.range);
        }
    }
}

/// A sliver on which Bishop's polynomials leave their registers' ranges inside the triangle
/// (found by a random search): before the contract the registers wrapped and `compare`
/// found 235 LSB.
fn bishop_sliver() -> ScreenScene {
    scene_of(&[Sliver {
        a: [25.184855948017784, 26.509170127098756],
        ang: 2.186904595974353,
        len: 15.875867683252608,
        t: 0.5217944533578356,
        w: 1.1941274540496307,
        n: [
            [0.3333648036832182, 0.9427979145422678, -0.0087185637847155],
            [0.7955909489190182, -0.605834170378443, 0.027558205905114375],
            [
                -0.9375675171228531,
                -0.34780332206016723,
                0.20695768587149435,
            ],
        ],
    }])
}

#[test]
fn a_bishop_sliver_that_leaves_the_range_is_split_and_stays_within_one_lsb() {
    let spec = Spec::builtin();
    let scene = bishop_sliver();
    let (d, s) = against_same(&spec, &scene, Method::Bishop);
    let r = s.stats.range;
    assert!(r.split > 0 && r.clamped_pixels > 0, "{r:?}");
    assert_eq!(d.coverage_mismatch, 0);
    assert!(
        d.max_abs <= 1,
        "max {} LSB at {:?}",
        d.max_abs,
        d.first_mismatch
    );
    assert!(check_registers(&spec, &scene, Method::Bishop).expect("registers") > 0);
}

/// A spec with another `output.pixel_bits`.
fn spec_with_pixel_bits(bits: u32) -> Spec {
    let mut s = Spec::builtin();
    s.output.pixel_bits = bits;
    s.validate("pixel_bits test").expect("valid spec");
    s
}

#[test]
fn every_pixel_width_is_within_one_lsb_of_its_method() {
    for bits in [4, 6, 7] {
        let spec = spec_with_pixel_bits(bits);
        for name in ["triangle", "default", "two-materials"] {
            let scene = shadelsi_scene::builtin(name).expect("built-in scene");
            for method in Method::ALL {
                let (d, _) = against_same(&spec, &scene, method);
                assert_eq!(d.coverage_mismatch, 0, "{bits} bits {name} {method}");
                assert!(
                    d.max_abs <= 1,
                    "{bits} bits {name} {method}: max {} LSB",
                    d.max_abs
                );
            }
        }
        // The brightest pixel reaches the full scale's range, not 8 bits'.
        let scene = shadelsi_scene::builtin("default").expect("default");
        let reference = render(&scene, RefMethod::Same(Method::KaiCubic), &spec);
        let top = *reference.pixels.iter().max().expect("pixels");
        assert!(u32::from(top) < (1 << bits) && u32::from(top) >= (1 << (bits - 1)));
    }
}
