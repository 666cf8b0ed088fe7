//! Shared helpers of the cross-crate regression suite (tests/*.rs): run a scene through the
//! setup and the model. Depends on every library crate; nothing depends on it.

use shadelsi_hw::{run, Chip, NoProbe, RunResult};
use shadelsi_scene::ScreenScene;
use shadelsi_setup::{setup, Method, Setup, SetupOptions};
use shadelsi_spec::Spec;

/// Set up and simulate one scene; returns the setup, the run totals and the frame buffer.
pub fn simulate(spec: &Spec, scene: &ScreenScene, method: Method) -> (Setup, RunResult, Vec<u8>) {
    let s = setup(spec, scene, method, SetupOptions::default()).expect("setup");
    let mut chip = Chip::new(spec, scene.width, scene.height);
    let r = run(&mut chip, &s.words, &mut NoProbe, None);
    (s, r, chip.frame_buffer().to_vec())
}
