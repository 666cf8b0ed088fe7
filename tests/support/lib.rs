//! Shared helpers of the cross-crate regression suite (tests/*.rs): run a scene through the
//! setup and the model. Depends on every library crate; nothing depends on it.

use shadelsi_hw::{run, Chip, NoProbe, RunResult};
use shadelsi_lab::compare::{compare_with, Against};
use shadelsi_reference::compare::ImageDiff;
use shadelsi_reference::RefMethod;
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

/// What `shadelsi compare` does ([`shadelsi_lab::compare`]): the model's frame buffer over
/// the pixels its spans write, against the f64 reference of `against`, with the run's totals
/// and the model's frame buffer.
pub fn compare(
    spec: &Spec,
    scene: &ScreenScene,
    method: Method,
    against: RefMethod,
) -> (ImageDiff, RunResult, Vec<u8>) {
    let reference = shadelsi_reference::render(scene, against, spec);
    let kind = match against {
        RefMethod::Phong => Against::Phong,
        RefMethod::Same(_) => Against::Same,
    };
    let c = compare_with(spec, scene, method, kind, reference).expect("setup");
    let r = RunResult {
        counters: c.model.counters,
        status: c.model.status,
        truncated: c.model.truncated,
    };
    (c.diff, r, c.model.pixels)
}

pub mod corpus;
pub mod fuzz;
pub mod golden;
