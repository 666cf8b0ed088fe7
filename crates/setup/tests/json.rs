//! The streamed JSON setup holds exactly what the in-memory setup holds, at each detail level.

use serde_json::Value;
use shadelsi_setup::json::{write_json, Detail};
use shadelsi_setup::{setup, Method, SetupOptions};
use shadelsi_spec::Spec;

#[test]
fn streamed_json_equals_the_setup_it_streams() {
    let spec = Spec::builtin();
    let digits = spec.bus.width.div_ceil(4) as usize;
    for name in ["two-materials", "triangle"] {
        let scene = shadelsi_scene::builtin(name).expect("built-in scene");
        for method in [Method::Gouraud, Method::KaiSmooth] {
            for detail in [Detail::Summary, Detail::Triangle, Detail::Span] {
                let mut buf = Vec::new();
                let streamed = write_json(&spec, &scene, method, detail, &mut buf).expect("json");
                let got: Value = serde_json::from_slice(&buf).expect("valid JSON");
                let opts = SetupOptions {
                    detail: detail == Detail::Span,
                    skip_triangles: detail == Detail::Summary,
                };
                let s = setup(&spec, &scene, method, opts).expect("setup");
                assert_eq!(streamed.words, s.words, "{name} {method}");
                let mut want = serde_json::to_value(&s).expect("value");
                if detail == Detail::Summary {
                    want.as_object_mut().unwrap().remove("triangles");
                } else {
                    let hex: Vec<String> =
                        s.words.iter().map(|w| format!("{w:0digits$x}")).collect();
                    want["words"] = serde_json::json!(hex);
                    assert!(!s.triangles.is_empty());
                }
                // Through text, as `got` went (serde_json's float parsing is not exact).
                let want: Value =
                    serde_json::from_str(&serde_json::to_string(&want).unwrap()).unwrap();
                assert_eq!(got, want, "{name} {method} {detail:?}");
            }
        }
    }
}
