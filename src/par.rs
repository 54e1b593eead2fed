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

/// `f` over each of `items`, few and unequal (a garment's patches), on up to [`threads`]
/// threads: dealt out costliest first, each to the thread with the least cost so far, so one
/// large item does not wait behind others; the results in the items' order.
pub fn map_by_cost<T: Sync, R: Send>(
    items: &[T],
    cost: impl Fn(&T) -> f64,
    f: impl Fn(&T) -> R + Sync,
) -> Vec<R> {
    let n = threads().min(items.len());
    if n <= 1 {
        return items.iter().map(f).collect();
    }
    let mut by_cost: Vec<(usize, f64)> = items.iter().map(&cost).enumerate().collect();
    by_cost.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    let mut bins: Vec<(f64, Vec<usize>)> = vec![(0.0, Vec::new()); n];
    for (i, c) in by_cost {
        let bin = bins
            .iter_mut()
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .expect("a bin");
        bin.0 += c;
        bin.1.push(i);
    }
    let f = &f;
    let run = move |bin: &[usize]| -> Vec<(usize, R)> {
        bin.iter().map(|&i| (i, f(&items[i]))).collect()
    };
    let done: Vec<(usize, R)> = std::thread::scope(|s| {
        let handles: Vec<_> = bins[1..].iter().map(|b| s.spawn(|| run(&b.1))).collect();
        let mut out = run(&bins[0].1);
        for h in handles {
            out.extend(h.join().expect("a worker thread panicked"));
        }
        out
    });
    let mut slots: Vec<Option<R>> = (0..items.len()).map(|_| None).collect();
    for (i, r) in done {
        slots[i] = Some(r);
    }
    slots
        .into_iter()
        .map(|r| r.expect("every item mapped"))
        .collect()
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

    /// Unequal items dealt out by cost come back in their own order, the same as serially.
    #[test]
    fn items_by_cost_come_back_in_order() {
        let v: Vec<u64> = vec![900, 5, 300, 300, 1, 2000, 7];
        let out = super::map_by_cost(&v, |&x| x as f64, |&x| x * 3 + 1);
        assert_eq!(out, v.iter().map(|x| x * 3 + 1).collect::<Vec<_>>());
        assert!(super::map_by_cost(&v[..0], |&x| x as f64, |&x| x).is_empty());
    }
}
