//! `Batch::step` allocates nothing: a counting global allocator sees no allocation over 40
//! control steps of 8 robots (after a warm-up step), on rayon pools of 1 and 2 threads, with
//! reset by mask between steps (without domain randomisation a reset reuses the model and the
//! track's storage, so it allocates nothing either). Only the allocations of the measured pool's
//! worker threads count (another pool's threads starting or exiting meanwhile do not), and this
//! is the only test in the file.

use env_core::prelude::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

/// Allocations made by threads of the pool being measured.
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
/// The pool being measured (0: none).
static MEASURED: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// The pool this thread belongs to (0: none).
    static POOL: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    let pool = POOL.try_with(Cell::get).unwrap_or(0);
    if pool != 0 && pool == MEASURED.load(Ordering::SeqCst) {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_while_stepping(threads: usize) -> usize {
    let n = 8;
    let config = EnvConfig { control_dt: 0.01, max_steps: Some(7), ..EnvConfig::default() };
    let mut batch = Batch::new(config, n).unwrap();
    let mut obs = vec![0.0f32; n * OBS_DIM];
    let (mut reward, mut terminated, mut truncated) = (vec![0.0f32; n], vec![false; n], vec![false; n]);
    let mut mask = vec![false; n];
    let mut info = BatchInfo::new(n);
    let actions: Vec<f32> = (0..n * ACTION_DIM).map(|i| ((i * 37 % 17) as f32 / 8.0) - 1.0).collect();
    batch.reset(1, &mut obs).unwrap();
    let id = threads; // one pool per thread count
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .start_handler(move |_| POOL.with(|p| p.set(id)))
        .build()
        .unwrap();
    // Let every worker start up (thread start-up allocates) before measuring.
    pool.broadcast(|_| ());
    pool.install(|| {
        batch.step(&actions, &mut obs, &mut reward, &mut terminated, &mut truncated).unwrap();
        ALLOCATIONS.store(0, Ordering::SeqCst);
        MEASURED.store(id, Ordering::SeqCst);
        let probe = std::hint::black_box(vec![0u8; 16]);
        let sanity = ALLOCATIONS.swap(0, Ordering::SeqCst);
        drop(probe);
        assert_eq!(sanity, 1, "the counter counts this pool's allocations");
        let mut ended = 0;
        for _ in 0..40 {
            batch.step(&actions, &mut obs, &mut reward, &mut terminated, &mut truncated).unwrap();
            batch.write_info(&mut info).unwrap();
            for i in 0..n {
                mask[i] = terminated[i] || truncated[i];
                ended += mask[i] as usize;
            }
            batch.reset_mask(&mask, &mut obs).unwrap();
        }
        MEASURED.store(0, Ordering::SeqCst);
        assert!(ended > n, "robots were reset while measuring ({ended})");
        ALLOCATIONS.load(Ordering::SeqCst)
    })
}

#[test]
fn stepping_allocates_nothing() {
    assert_eq!(allocations_while_stepping(1), 0, "1 thread");
    assert_eq!(allocations_while_stepping(2), 0, "2 threads");
}
