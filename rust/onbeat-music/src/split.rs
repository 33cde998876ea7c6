//! Work split over the machine's cores: the decimation and the spectrogram compute each
//! output from the input alone, so contiguous pieces of the output go to scoped threads.
//! Every output is computed by the same code in the same order whatever the number of
//! threads, so the result is the same to the bit on one core or many (a test checks it).
//!
//! Why threads and not rayon: two loops want it, both one level deep; `std::thread::scope`
//! does that without a dependency and a global pool inside a Blender process.

/// At most this many threads (beyond it the memory bandwidth, not the cores, bounds the
/// decimation and the spectrogram of a song).
const MAX_THREADS: usize = 8;

/// Pieces of at least this many output items each: below it a thread costs more than it
/// saves (a spawn is tens of microseconds, an item well under one).
const MIN_ITEMS_PER_THREAD: usize = 16_384;

/// How many threads to use for `items` outputs: one per available core, at most
/// [`MAX_THREADS`], fewer for short inputs (`ONBEAT_THREADS` overrides, for measuring
/// and for the test that one thread and several agree).
pub(crate) fn threads_for(items: usize) -> usize {
    let cores = std::env::var("ONBEAT_THREADS")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
        .filter(|&n| n >= 1)
        .unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
                .min(MAX_THREADS)
        });
    cores.min(items / MIN_ITEMS_PER_THREAD).max(1)
}

/// Runs `work(first_item, piece)` over `out` cut into `threads` contiguous pieces whose
/// lengths are multiples of `unit` items (the last takes the rest), each piece on its own
/// scoped thread (the first on the caller's).
pub(crate) fn for_pieces<T: Send>(
    out: &mut [T],
    unit: usize,
    threads: usize,
    work: impl Fn(usize, &mut [T]) + Sync,
) {
    let unit = unit.max(1);
    let units = out.len().div_ceil(unit);
    let threads = threads.clamp(1, units.max(1));
    if threads == 1 {
        work(0, out);
        return;
    }
    let per = units.div_ceil(threads) * unit;
    std::thread::scope(|scope| {
        let mut rest = out;
        let mut first = 0;
        let mut mine = None;
        while !rest.is_empty() {
            let take = per.min(rest.len());
            let (piece, tail) = rest.split_at_mut(take);
            if mine.is_none() {
                mine = Some((first, piece));
            } else {
                let work = &work;
                let start = first;
                scope.spawn(move || work(start, piece));
            }
            first += take;
            rest = tail;
        }
        if let Some((start, piece)) = mine {
            work(start, piece);
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_item_is_visited_once_with_its_index() {
        for threads in [1, 2, 3, 7] {
            for len in [0, 1, 5, 16, 100, 1001] {
                let mut out = vec![usize::MAX; len];
                for_pieces(&mut out, 16, threads, |first, piece| {
                    for (k, v) in piece.iter_mut().enumerate() {
                        assert_eq!(*v, usize::MAX, "visited twice");
                        *v = first + k;
                    }
                });
                assert!(
                    out.iter().enumerate().all(|(i, &v)| i == v),
                    "{threads} {len}"
                );
            }
        }
    }

    #[test]
    fn short_work_stays_on_one_thread() {
        assert_eq!(threads_for(100), 1);
        assert!(threads_for(100 * MIN_ITEMS_PER_THREAD) >= 1);
    }
}
