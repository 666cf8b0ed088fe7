//! Generation without the HDL tools: the files, the localparams from the spec, the mode
//! table from `spec.modes()`, the stimulus format. (The co-simulation itself is in the root
//! package's tests/cosim.rs.)

use shadelsi_rtl::{generate, spec_for_mode, Entry, FileKind, Stimulus};
use shadelsi_spec::Spec;

#[test]
fn the_builtin_spec_generates_every_file() {
    let rtl = generate(&Spec::builtin()).unwrap();
    let names = rtl.names(&[FileKind::Synth]);
    assert_eq!(
        names,
        ["shadelsi_chip.v", "shadelsi_fifo.v", "shadelsi_table.v"]
    );
    for f in &rtl.files {
        if f.name.ends_with(".v") {
            let module = f.name.trim_end_matches(".v");
            assert!(
                f.text.contains(&format!("module {module}")),
                "{} must hold module {module}",
                f.name
            );
        }
    }
}

#[test]
fn widths_and_the_mode_table_come_from_the_spec() {
    let spec = Spec::builtin();
    let chip = &generate(&spec).unwrap().files[0].text;
    for (lp, v) in [
        ("BUS_W", spec.bus.width),
        ("D_W", spec.channels.d.width),
        ("S_W", spec.channels.s.width),
        ("ZW", spec.depth.width),
        ("ZBUF_W", spec.depth.zbuf_bits),
        ("COORD_W", spec.frame.coord_bits),
        ("TAB_IDX_W", spec.output.table_addr_bits + 1),
    ] {
        assert!(
            chip.contains(&format!("localparam integer {lp} = {v};")),
            "{lp} = {v} missing"
        );
    }
    // Every adder assignment of every mode is in the generated mode table.
    for m in spec.modes() {
        for (ph, ops) in m.phases.iter().enumerate() {
            for (d, s) in ops {
                let c = format!("{} phase {ph}: {} += {}", m.name, d.name(), s.name());
                assert!(chip.contains(&c), "mode table lacks `{c}`");
            }
        }
    }
    // Another width in the spec is another localparam, and nothing else needs to change.
    let mut v: serde_json::Value = serde_json::from_str(shadelsi_spec::BUILTIN_JSON).unwrap();
    // (46 bits: s9.36 still holds twice the full scale, the spec's rule.)
    v["channels"]["d"]["width"] = 46.into();
    v["loads"]["d"] = serde_json::json!([32, 32, 46, 46]);
    let narrow = Spec::parse(&v.to_string(), "narrow.json").unwrap();
    let chip = &generate(&narrow).unwrap().files[0].text;
    assert!(chip.contains("localparam integer D_W = 46;"));
}

#[test]
fn a_chip_of_one_mode_has_only_that_mode() {
    let spec = Spec::builtin();
    for m in spec.modes() {
        let one = spec_for_mode(&spec, &m.name).unwrap();
        let chip = &generate(&one).unwrap().files[0].text;
        for other in spec.modes() {
            let has = chip.contains(&format!("// {}\n", other.name));
            assert_eq!(
                has,
                other.name == m.name,
                "{} in the {} chip",
                other.name,
                m.name
            );
        }
    }
    assert!(spec_for_mode(&spec, "nope").is_err());
}

#[test]
fn the_stimulus_text_round_trips() {
    let s = Stimulus::vector(&[0x1000_1003, 0x2000_0001], &[0xe000_0000]);
    assert_eq!(s.entries[2], Entry::Wait);
    let t = s.to_text(32);
    assert_eq!(t, "10001003\n20000001\nwait\ne0000000\nwait\n");
    assert_eq!(Stimulus::parse(&t).unwrap(), s);
    assert_eq!(s.plain_words(), None);
    assert!(Stimulus::parse("xyz\n").is_err());
    let p = Stimulus::from_words(&[1, 2]);
    assert_eq!(p.plain_words(), Some(vec![1, 2]));
}

#[test]
fn a_power_table_too_small_for_two_banks_is_refused_with_its_field() {
    let mut spec = Spec::builtin();
    spec.output.table_addr_bits = 1;
    spec.validate("test").unwrap();
    let Err(e) = generate(&spec) else {
        panic!("the RTL must refuse a 3-entry table");
    };
    let msg = e.to_string();
    assert!(msg.contains("output.table_addr_bits 1"), "{msg}");
    assert!(msg.contains("at least 2"), "{msg}");
}
