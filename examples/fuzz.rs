//! A long fuzzing campaign over the readers of outside data (see `tests/support/fuzz.rs`):
//! `cargo run --release --no-default-features --example fuzz -- [READER|all] [RUNS] [SEED]`.
//! Inputs that panic are kept in `tests/data/fuzz/<reader>/`, where the replay test reads them;
//! the largest single allocation any input made is reported (a reader must not ask for more
//! than a file could hold).

#[path = "../tests/support/fuzz.rs"]
mod harness;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The largest single allocation seen.
static LARGEST: AtomicUsize = AtomicUsize::new(0);

struct Watch;

// SAFETY: every call is passed to the system allocator unchanged; only the size is noted.
unsafe impl GlobalAlloc for Watch {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        LARGEST.fetch_max(l.size(), Ordering::Relaxed);
        // SAFETY: as the caller's contract for `alloc`.
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        // SAFETY: `p` came from `alloc` above with `l`.
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        LARGEST.fetch_max(n, Ordering::Relaxed);
        // SAFETY: as the caller's contract for `realloc`.
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static ALLOC: Watch = Watch;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let which = args.first().map_or("all", String::as_str);
    let runs: usize = args
        .get(1)
        .and_then(|r| r.parse().ok())
        .unwrap_or(1_000_000);
    let seed: u64 = args
        .get(2)
        .and_then(|r| r.parse().ok())
        .unwrap_or(0x2545_F491_4F6C_DD1D);
    std::panic::set_hook(Box::new(|_| {}));
    for r in harness::READERS
        .iter()
        .filter(|r| which == "all" || r.name == which)
    {
        LARGEST.store(0, Ordering::Relaxed);
        let keep = harness::root().join("tests/data/fuzz").join(r.name);
        let t = std::time::Instant::now();
        let found = harness::campaign(r, runs, seed, Some(&keep));
        let s = t.elapsed().as_secs_f64();
        println!(
            "{:<12} {runs} inputs in {s:.1} s ({:.0}/s): {} panicked; largest allocation {:.1} KiB",
            r.name,
            runs as f64 / s,
            found.len(),
            LARGEST.load(Ordering::Relaxed) as f64 / 1024.0
        );
    }
}
