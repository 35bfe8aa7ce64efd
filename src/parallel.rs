//! Splitting per-vertex work over rayon's threads, or running it in place on one thread.

use rayon::prelude::*;

/// Vertices per parallel task: large enough to amortise scheduling, small enough to balance.
pub(crate) const CHUNK: usize = 4096;

/// Calls `f(first, chunk)` over consecutive chunks of `data` (`first` is the index of the
/// chunk's first element): in parallel on the current rayon pool when `parallel` is set,
/// otherwise once over the whole slice on the calling thread.
pub(crate) fn for_each_chunk<T: Send>(
    parallel: bool,
    data: &mut [T],
    f: impl Fn(usize, &mut [T]) + Sync,
) {
    if parallel && data.len() > CHUNK {
        data.par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(i, chunk)| f(i * CHUNK, chunk));
    } else {
        f(0, data);
    }
}
