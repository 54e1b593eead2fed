//! Milliseconds for the stage timings on every target. Natively the system's monotonic clock; in
//! the browser, where the standard library has no clock (`std::time::Instant::now` panics on
//! `wasm32-unknown-unknown`), the page's `performance.now()`, which the module imports as
//! `env.hakka_now_ms` (`web/tryon-worker.js` hands it over).

/// A running stopwatch: [`Stopwatch::ms`] is the time since [`Stopwatch::start`].
#[derive(Clone, Copy, Debug)]
pub struct Stopwatch(f64);

impl Stopwatch {
    pub fn start() -> Stopwatch {
        Stopwatch(now_ms())
    }

    /// Milliseconds since the start.
    pub fn ms(&self) -> f64 {
        now_ms() - self.0
    }
}

#[cfg(not(target_arch = "wasm32"))]
fn now_ms() -> f64 {
    static ORIGIN: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
    ORIGIN
        .get_or_init(std::time::Instant::now)
        .elapsed()
        .as_secs_f64()
        * 1e3
}

#[cfg(target_arch = "wasm32")]
fn now_ms() -> f64 {
    #[link(wasm_import_module = "env")]
    unsafe extern "C" {
        fn hakka_now_ms() -> f64;
    }
    // SAFETY: the import takes nothing and returns a number; the worker provides it.
    unsafe { hakka_now_ms() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stopwatch_counts_the_time_slept() {
        let s = Stopwatch::start();
        std::thread::sleep(std::time::Duration::from_millis(20));
        let ms = s.ms();
        assert!((20.0..2000.0).contains(&ms), "{ms} ms");
    }
}
