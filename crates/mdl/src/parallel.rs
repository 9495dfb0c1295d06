//! The per-shape loops of the objectives, on rayon's pool when there is enough work.

use rayon::prelude::*;

/// Work (shapes x rule points) from which the per-shape loops run on rayon's pool: below it
/// the pool's start-up costs more than it saves (line-bump: 4 shapes x 150
/// points).
const PARALLEL_WORK: usize = 20_000;

/// `f(0), ..., f(ns - 1)` in order, on rayon's pool when `work` is at least
/// [`PARALLEL_WORK`]. Each shape's result is computed alone, so the numbers do not depend
/// on the number of threads.
pub(crate) fn per_shape<T: Send>(
    ns: usize,
    work: usize,
    f: impl Fn(usize) -> T + Sync + Send,
) -> Vec<T> {
    if work < PARALLEL_WORK {
        (0..ns).map(f).collect()
    } else {
        (0..ns).into_par_iter().map(f).collect()
    }
}
