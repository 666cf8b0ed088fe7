//! Any command words into the chip of the built-in spec, through its driver: never panics, and
//! the fast path, its portable build and the stepped model end every slice in equal state
//! (`shadelsi_suite::fuzz::words`). Input layout: byte 0 and 1 the frame memory's width and
//! height (1 + b % 64), bytes 2 and 3 two slice lengths, then the words, 8 bytes each,
//! little-endian (`fuzz/seeds/words/` holds the built-in scenes' streams in this layout).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if data.len() < 4 {
        return;
    }
    let mem = (1 + u32::from(data[0]) % 64, 1 + u32::from(data[1]) % 64);
    let slices = [1 + u64::from(data[2]) * 5, 1 + u64::from(data[3])];
    let words: Vec<u64> = data[4..]
        .chunks(8)
        .map(|c| {
            let mut b = [0u8; 8];
            b[..c.len()].copy_from_slice(c);
            u64::from_le_bytes(b)
        })
        .collect();
    shadelsi_suite::fuzz::words(mem, &words, &slices);
});
