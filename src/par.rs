//! Data parallelism without a pool: a slice cut into one chunk per core, each mapped on a scoped
//! thread, the results joined in order — so the answer is the same on one core or many. Small
//! inputs (and the web build, which has no threads) run on the calling thread.

/// Below this many items a thread costs more than it saves.
pub const MIN_PARALLEL: usize = 1024;

/// The number of threads to use: the machine's cores, or `HAKKA_THREADS` when set (1 = serial).
pub fn threads() -> usize {
    if cfg!(target_arch = "wasm32") {
        return 1;
    }
    std::env::var("HAKKA_THREADS")
        .ok()
        .and_then(|s| s.parse().ok())
        .filter(|&n: &usize| n >= 1)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// `f` over `items` in chunks, in parallel; the chunks' outputs concatenated in order.
pub fn map_chunks<T: Sync, R: Send>(items: &[T], f: impl Fn(&[T]) -> Vec<R> + Sync) -> Vec<R> {
    map_chunks_of(items, MIN_PARALLEL / 2, f)
}

/// As [`map_chunks`], a thread started only for every `per_thread` items (heavy items, such
/// as an image's rows, want few per thread).
pub fn map_chunks_of<T: Sync, R: Send>(
    items: &[T],
    per_thread: usize,
    f: impl Fn(&[T]) -> Vec<R> + Sync,
) -> Vec<R> {
    let n = threads().min(items.len() / per_thread.max(1)).max(1);
    if n == 1 {
        return f(items);
    }
    let size = items.len().div_ceil(n);
    std::thread::scope(|s| {
        let handles: Vec<_> = items
            .chunks(size)
            .skip(1)
            .map(|c| s.spawn(|| f(c)))
            .collect();
        let mut out = f(&items[..size.min(items.len())]);
        for h in handles {
            out.extend(h.join().expect("a worker thread panicked"));
        }
        out
    })
}

/// As [`map_chunks`], each chunk handed over mutably (per-item state kept between calls), and
/// a thread started only for every `per_thread` items (cheap items want many per thread).
pub fn map_chunks_mut<T: Send, R: Send>(
    items: &mut [T],
    per_thread: usize,
    f: impl Fn(&mut [T]) -> Vec<R> + Sync,
) -> Vec<R> {
    let n = threads().min(items.len() / per_thread.max(1)).max(1);
    if n == 1 {
        return f(items);
    }
    let size = items.len().div_ceil(n);
    std::thread::scope(|s| {
        let mut chunks = items.chunks_mut(size);
        let first = chunks.next().expect("non-empty");
        let f = &f;
        let handles: Vec<_> = chunks.map(|c| s.spawn(move || f(c))).collect();
        let mut out = f(first);
        for h in handles {
            out.extend(h.join().expect("a worker thread panicked"));
        }
        out
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn chunks_come_back_in_order() {
        let v: Vec<u32> = (0..10_001).collect();
        let out = super::map_chunks(&v, |c| c.iter().map(|x| x * 2).collect());
        assert_eq!(out, v.iter().map(|x| x * 2).collect::<Vec<_>>());
        assert!(super::map_chunks(&v[..0], |c| c.to_vec()).is_empty());
    }
}
