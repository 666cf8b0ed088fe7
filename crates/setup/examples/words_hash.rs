//! Fingerprints of the setup output (command words and the detailed JSON records) for every
//! built-in scene and method and for the stress mesh: run before and after a change to the
//! setup to check that it produces bit-identical output.
//!
//!     cargo run --release -p shadelsi-setup --example words_hash

use shadelsi_setup::{setup, Method, SetupOptions};
use shadelsi_spec::Spec;
use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};

fn h<T: Hash + ?Sized>(v: &T) -> u64 {
    let mut s = DefaultHasher::new();
    v.hash(&mut s);
    s.finish()
}

fn main() {
    let spec = Spec::builtin();
    let detail = SetupOptions {
        detail: true,
        ..Default::default()
    };
    for (name, _) in shadelsi_scene::builtin_list() {
        let scene = shadelsi_scene::builtin(name).expect("built-in scene");
        for m in Method::ALL {
            let s = setup(&spec, &scene, m, detail).expect("setup");
            let json = serde_json::to_string(&s).expect("json");
            println!(
                "{name:<14} {:<10} words {:>8} {:016x} json {:016x}",
                m.name(),
                s.words.len(),
                h(&s.words[..]),
                h(json.as_str())
            );
        }
    }
    let stress = shadelsi_scene::stress_scene(100_000, 1920, 1080);
    for m in Method::ALL {
        let s = setup(&spec, &stress, m, SetupOptions::default()).expect("setup");
        let json = serde_json::to_string(&s.triangles).expect("json");
        println!(
            "{:<14} {:<10} words {:>8} {:016x} json {:016x}",
            stress.name,
            m.name(),
            s.words.len(),
            h(&s.words[..]),
            h(json.as_str())
        );
    }
}
