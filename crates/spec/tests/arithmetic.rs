//! The shared chip arithmetic (`OutputShifts` methods, `step_registers`) at exact values of the
//! built-in spec: f_d 36 fraction bits and the sum 4 (fd_shift 32, half 8), f_s 54 (fs_shift
//! 35, 6 interpolation bits), 4097 table entries at the sum's fraction bits (table_shift 0).

use shadelsi_spec::{step_registers, Spec};

#[test]
fn builtin_shifts_are_the_ones_these_values_assume() {
    let o = Spec::builtin().output_shifts();
    let got = (
        o.fd_shift,
        o.fs_shift,
        o.interp,
        o.half,
        o.out_shift,
        o.table_shift,
    );
    assert_eq!(got, (32, 35, 6, 8, 4, 0));
    assert_eq!((o.table_max, o.pix_max, o.tap_max), (4096, 255, 8191));
}

#[test]
fn pixel_rounds_half_up_and_saturates() {
    let o = Spec::builtin().output_shifts();
    let none = [0u32; 4097];
    // 2.5 LSB of diffuse: rounded up to 3; 2.4375 down to 2.
    assert_eq!(o.shade(&none, 0, 40 << 32, 0, false), (0, 0, 3));
    assert_eq!(o.shade(&none, 0, 39 << 32, 0, false), (0, 0, 2));
    // Negative f_d gives no tap; ambient 1.0 LSB stays; 300 LSB saturates.
    assert_eq!(o.shade(&none, 16, -(5 << 32), 0, false).2, 1);
    assert_eq!(o.shade(&none, 0, 300 << 36, 0, false).2, 255);
}

#[test]
fn table_entry_interpolates_with_rounding_and_clamps() {
    let o = Spec::builtin().output_shifts();
    let mut table = [0u32; 4097];
    table[11] = 1;
    table[4096] = 4080;
    // Address t = 10 + 32/64: e_10 + round((1 - 0) * 32 / 64) = 1 (0 without the rounding).
    let fs = |t: i64| (2 * t - 1) << 35;
    assert_eq!(o.table_address(fs(10 * 64 + 32)), 10 * 64 + 32);
    assert_eq!(o.shade(&table, 0, 0, fs(10 * 64 + 32), true), (10, 1, 0));
    assert_eq!(o.shade(&table, 0, 0, fs(10 * 64 + 31), true), (10, 0, 0));
    // Past the top: the last entry (4080 at 4 fraction bits = 255).
    assert_eq!(
        o.shade(&table, 0, 0, fs(5000 * 64), true),
        (4096, 4080, 255)
    );
    // Specular off: no table term.
    assert_eq!(o.shade(&table, 0, 0, fs(4096 * 64), false), (0, 0, 0));
}

#[test]
fn zbuf_key_saturates_at_both_ends() {
    let o = Spec::builtin().output_shifts();
    assert_eq!(o.zbuf_key(-1), 0);
    assert_eq!(o.zbuf_key(5 << o.z_shift), 5);
    assert_eq!(o.zbuf_key(i64::MAX), o.zq_max as u32);
}

#[test]
fn step_registers_reads_old_values_and_wraps() {
    let mut r = [1i64, 2, 3, 4];
    step_registers(&mut r, 0b111, 64 - 8);
    assert_eq!(r, [3, 5, 7, 4]);
    let mut r = [1i64, 2, 3, 4];
    step_registers(&mut r, 0b010, 64 - 8);
    assert_eq!(r, [1, 5, 3, 4]);
    // 127 + 1 at 8 bits wraps to -128.
    let mut r = [127i64, 1, 0, 0];
    step_registers(&mut r, 0b001, 64 - 8);
    assert_eq!(r[0], -128);
}
