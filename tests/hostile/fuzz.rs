//! The fuzz targets' entries (`emberpath::fuzzing`), run on stable over the same seeds as
//! `cargo fuzz` (fuzz/make_seeds.py, from ../shared/data and assets/), seeded mutations of them
//! and every input a fuzzing run found (tests/hostile/regressions/TARGET/), so that a reader
//! that panics again fails CI.

use std::path::Path;

use rand::{Rng, SeedableRng};

/// Runs `make_seeds.py` into a scratch folder; `None` (a printed skip) without Python or data.
fn seeds() -> Option<super::common::Scratch> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let data = root.join("../shared/data");
    if !data.exists() {
        assert!(
            std::env::var("EMBERPATH_REQUIRE_DATA").as_deref() != Ok("1"),
            "{} is missing and EMBERPATH_REQUIRE_DATA=1",
            data.display()
        );
        println!("skipped: {} not found", data.display());
        return None;
    }
    let out = super::common::scratch("fuzz-seeds");
    let status = std::process::Command::new("python3")
        .arg(root.join("fuzz/make_seeds.py"))
        .arg(&*out)
        .stdout(std::process::Stdio::null())
        .status()
        .expect("python3 runs make_seeds.py");
    assert!(status.success(), "make_seeds.py failed");
    Some(out)
}

fn files_in(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut files: Vec<(String, Vec<u8>)> = entries
        .filter_map(Result::ok)
        .filter(|e| e.path().is_file())
        .map(|e| {
            let bytes = std::fs::read(e.path()).expect("read seed");
            (e.file_name().to_string_lossy().into_owned(), bytes)
        })
        .collect();
    files.sort();
    files
}

/// Text fragments worth splicing into text formats: huge, negative, not-a-number.
const HOSTILE_WORDS: [&[u8]; 8] = [
    b"4294967295",
    b"18446744073709551616",
    b"1e308",
    b"-1",
    b"nan",
    b"0",
    b"\"../../../../dev/zero\"",
    b"99999999999",
];

/// One seeded mutation of `seed`: flipped bits, a replaced byte, a splice of a hostile word, a
/// cut, or a repeated block.
fn mutate(seed: &[u8], rng: &mut impl Rng) -> Vec<u8> {
    let mut out = seed.to_vec();
    for _ in 0..rng.random_range(1..=4) {
        let len = out.len();
        match rng.random_range(0..5) {
            0 if len > 0 => {
                let i = rng.random_range(0..len);
                out[i] ^= 1 << rng.random_range(0..8);
            }
            1 if len > 0 => {
                let i = rng.random_range(0..len);
                out[i] = [0u8, 0xff, 0x7f, 0x80, b'9'][rng.random_range(0..5)];
            }
            2 => {
                let i = rng.random_range(0..=len);
                let word = HOSTILE_WORDS[rng.random_range(0..HOSTILE_WORDS.len())];
                // Replace the number-like run at i, if any, so headers get the hostile value.
                let end = (i..len)
                    .find(|&j| !out[j].is_ascii_alphanumeric() && out[j] != b'.')
                    .unwrap_or(len);
                out.splice(i..end, word.iter().copied());
            }
            3 if len > 0 => out.truncate(rng.random_range(0..len)),
            _ if len > 0 => {
                let a = rng.random_range(0..len);
                let b = (a + rng.random_range(1..=64)).min(len);
                let block = out[a..b].to_vec();
                out.splice(a..a, block);
            }
            _ => out.push(rng.random()),
        }
    }
    out
}

fn run_entry(name: &str, entry: fn(&[u8]), input: &[u8], what: &str) {
    let outcome = std::panic::catch_unwind(|| entry(input));
    assert!(
        outcome.is_ok(),
        "{name} panicked on {what} ({} bytes)",
        input.len()
    );
}

#[test]
fn every_reader_survives_seeds_mutations_and_past_crashes() {
    let regressions = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/hostile/regressions");
    let seeds = seeds();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
    let mut runs = 0usize;
    for (name, entry) in emberpath::fuzzing::ENTRIES {
        for (file, bytes) in files_in(&regressions.join(name)) {
            run_entry(name, entry, &bytes, &format!("regression {file}"));
            runs += 1;
        }
        let Some(dir) = &seeds else { continue };
        let seeded = files_in(&dir.join(name));
        assert!(!seeded.is_empty(), "no seeds for {name}");
        for (file, bytes) in seeded {
            run_entry(name, entry, &bytes, &format!("seed {file}"));
            // Fewer mutations of the big seeds, so the whole test stays under a minute.
            let count = (20_000_000 / bytes.len().max(1)).clamp(20, 400);
            for k in 0..count {
                let mutated = mutate(&bytes, &mut rng);
                run_entry(name, entry, &mutated, &format!("mutation {k} of {file}"));
                runs += 1;
            }
        }
    }
    println!(
        "{runs} inputs through {} readers",
        emberpath::fuzzing::ENTRIES.len()
    );
    if let Some(dir) = seeds {
        let _ = std::fs::remove_dir_all(dir);
    }
}
