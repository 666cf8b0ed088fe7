//! The help texts say what the commands take: every chip method where a command takes one
//! (the texts are written by hand, so a new method must be added to each), and the scene
//! limits under their own heading, with nothing else there.

use shadelsi_setup::Method;
use std::process::Command;

fn help(cmd: &str) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_shadelsi"))
        .args([cmd, "--help"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{cmd} --help");
    String::from_utf8(o.stdout).unwrap()
}

#[test]
fn every_command_that_takes_a_method_names_them_all() {
    for cmd in [
        "render",
        "setup",
        "compare",
        "cosim",
        "reference",
        "machband",
        "trace",
        "vcd",
    ] {
        let h = help(cmd);
        for m in Method::ALL {
            assert!(
                h.contains(m.name()),
                "`{cmd} --help` does not name {}",
                m.name()
            );
        }
    }
}

#[test]
fn the_scene_limits_heading_holds_only_the_limits() {
    for cmd in ["render", "compare", "machband", "trace", "vcd", "reference"] {
        let h = help(cmd);
        let at = h
            .find("\nScene limits:\n")
            .unwrap_or_else(|| panic!("`{cmd} --help` has no Scene limits heading"));
        let flags: Vec<&str> = h[at..]
            .lines()
            .skip(2)
            .take_while(|l| l.is_empty() || l.starts_with(' '))
            .filter_map(|l| l.trim_start().strip_prefix("--"))
            .map(|l| l.split([' ', '=']).next().unwrap_or(""))
            .collect();
        assert_eq!(
            flags,
            ["max-triangles", "max-spans", "max-file-mib"],
            "`{cmd} --help`"
        );
    }
}
