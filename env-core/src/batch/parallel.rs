//! Data-parallel maps over independent work items (sweeps): rayon when the `parallel` feature is
//! on, a plain loop otherwise. Results keep the input order, so a sweep's output is the same
//! whatever the thread count.

use crate::error::ModelError;

/// The most threads a dedicated pool may have (the bindings' `num_threads`): 1024. Rayon starts
/// every thread of a pool when it builds it, each an OS thread with its own stack (2 MiB of
/// address space by default), so a pool of 10⁶ runs into the process's thread limit after
/// minutes of spawning; and the work is CPU-bound (one robot's control step, one sweep cell), so
/// threads beyond the cores only add switching. A fixed number rather than a multiple of this
/// machine's cores, so that a configuration accepted on one machine is accepted on every one
/// (like [`crate::budget::MAX_REQUEST_BYTES`]); 1024 is above the cores of any single machine
/// these pools run on.
pub const MAX_THREADS: usize = 1024;

/// `threads` as a pool size if it is in [1, [`MAX_THREADS`]], else an error naming
/// `num_threads`.
pub fn check_threads(threads: i64) -> Result<usize, ModelError> {
    match usize::try_from(threads) {
        Ok(k) if (1..=MAX_THREADS).contains(&k) => Ok(k),
        _ => Err(ModelError::option(
            "num_threads",
            threads as f64,
            &format!(
                "must be in [1, {MAX_THREADS}] or None: each is an OS thread started at once, and \
                 threads beyond the cores add no speed"
            ),
        )),
    }
}

/// `items.iter().map(f).collect()`, in parallel when the `parallel` feature is enabled.
pub fn map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync + Send) -> Vec<R> {
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        items.par_iter().map(f).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        items.iter().map(f).collect()
    }
}

/// Like [`map`] for fallible work: the first error in input order wins.
pub fn try_map<T: Sync, R: Send, E: Send>(
    items: &[T],
    f: impl Fn(&T) -> Result<R, E> + Sync + Send,
) -> Result<Vec<R>, E> {
    map(items, f).into_iter().collect()
}

/// `f(i, &mut items[i], &mut out[i * chunk..(i + 1) * chunk])` for every `i`, in parallel when
/// the `parallel` feature is enabled. Each call sees only its own item and its own chunk, so the
/// result does not depend on the thread count; nothing is allocated here (rayon splits the
/// index range in place).
///
/// # Panics
/// If `chunk` is 0 or `out.len() != items.len() * chunk`.
pub fn for_each_with_chunk<T: Send, U: Send>(
    items: &mut [T],
    out: &mut [U],
    chunk: usize,
    f: impl Fn(usize, &mut T, &mut [U]) + Sync + Send,
) {
    assert!(chunk > 0 && out.len() == items.len() * chunk, "one chunk of `out` per item");
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        items.par_iter_mut().zip(out.par_chunks_mut(chunk)).enumerate().for_each(|(i, (t, o))| f(i, t, o));
    }
    #[cfg(not(feature = "parallel"))]
    {
        items.iter_mut().zip(out.chunks_mut(chunk)).enumerate().for_each(|(i, (t, o))| f(i, t, o));
    }
}
