//! The readers of outside data against mutated inputs: every input kept in
//! `tests/data/fuzz/<reader>/` (once found to break a reader) is read again without a panic,
//! and a short campaign of fresh mutations finds none. Long campaigns: `cargo run --release
//! --no-default-features --example fuzz -- [READER] [RUNS]`.

#[path = "../support/fuzz.rs"]
mod harness;

use harness::{READERS, campaign, corpus, panics, seeds};

#[test]
fn every_kept_input_is_read_without_a_panic() {
    let mut read = 0;
    for r in READERS {
        assert!(!seeds(r.name).is_empty(), "{}: no seeds", r.name);
        for (path, bytes) in corpus(r.name) {
            assert!(
                !panics(r, &bytes),
                "{} panics on {}",
                r.name,
                path.display()
            );
            read += 1;
        }
    }
    println!("{read} kept inputs read again");
}

#[test]
fn a_short_campaign_finds_no_panic_in_any_reader() {
    // Quiet: a reader's panic is what the campaign looks for, not a message for the log.
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let mut found = Vec::new();
    for (k, r) in READERS.iter().enumerate() {
        let broke = campaign(r, 2_000, 0x9E37_79B9_7F4A_7C15 ^ k as u64, None);
        if let Some(first) = broke.first() {
            found.push(format!(
                "{}: {} of 2000 inputs panicked, the first {} bytes: {:?}",
                r.name,
                broke.len(),
                first.len(),
                &first[..first.len().min(64)]
            ));
        }
    }
    std::panic::set_hook(hook);
    assert!(found.is_empty(), "{}", found.join("\n"));
}

/// The campaign finds a panic where there is one: a reader that panics on any 0xFF byte is
/// caught on mutations of a seed that has none.
#[test]
fn the_campaign_catches_a_reader_that_panics() {
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let fragile = harness::Reader {
        name: "obj",
        read: |b| assert!(!b.contains(&0xFF), "a byte it cannot take"),
    };
    let seed_ok = seeds("obj").iter().all(|s| !panics(&fragile, s));
    let found = campaign(&fragile, 500, 7, None);
    std::panic::set_hook(hook);
    assert!(seed_ok, "the seeds themselves are read");
    assert!(found.len() > 10, "{} panics found", found.len());
    assert!(found.iter().all(|f| f.contains(&0xFF)));
}
