//! Data-parallel maps over independent work items (sweeps): rayon when the `parallel` feature is
//! on, a plain loop otherwise. Results keep the input order, so a sweep's output is the same
//! whatever the thread count.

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
