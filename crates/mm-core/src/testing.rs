//! Test helpers for `mm` crates and their users (feature `testing`).
//!
//! * [`CountingAlloc`]: a global allocator that counts allocations per thread, to prove
//!   that a call allocates nothing:
//!   ```ignore
//!   #[global_allocator]
//!   static ALLOC: mm_core::testing::CountingAlloc = mm_core::testing::CountingAlloc;
//!   let n = mm_core::testing::count_allocations(|| { /* call */ });
//!   assert_eq!(n, 0);
//!   ```
//! * [`strategies`]: proptest strategies for configurations and vectors.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

/// A global allocator wrapping [`System`] that counts allocations on the current thread.
#[derive(Debug, Clone, Copy, Default)]
pub struct CountingAlloc;

// SAFETY: every call is forwarded unchanged to `System`; the counter is a thread-local
// `Cell` with a const initialiser, which does not allocate.
unsafe impl GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Allocations made so far on this thread (only meaningful when [`CountingAlloc`] is the
/// global allocator).
pub fn allocations() -> usize {
    COUNT.with(|c| c.get())
}

/// Runs `f` and returns how many heap allocations it made on this thread.
pub fn count_allocations<R>(f: impl FnOnce() -> R) -> usize {
    let before = allocations();
    let r = f();
    let after = allocations();
    std::hint::black_box(r);
    after - before
}

/// Proptest strategies shared by the crates' property tests.
pub mod strategies {
    use proptest::prelude::*;

    /// A vector of `n` values, each uniform in `[lo, hi]`.
    pub fn vector(n: usize, lo: f64, hi: f64) -> impl Strategy<Value = Vec<f64>> {
        proptest::collection::vec(lo..=hi, n)
    }

    /// A configuration for a model with `nq` coordinates, each in `[-π, π]`.
    pub fn configuration(nq: usize) -> impl Strategy<Value = Vec<f64>> {
        vector(nq, -std::f64::consts::PI, std::f64::consts::PI)
    }

    /// A configuration for a [`crate::Kinematics`] model, each coordinate in `[-π, π]`.
    pub fn configuration_of(model: &dyn crate::Kinematics) -> impl Strategy<Value = Vec<f64>> {
        configuration(model.nq())
    }

    /// A velocity for a model with `nv` coordinates, each in `[-2, 2]`.
    pub fn velocity(nv: usize) -> impl Strategy<Value = Vec<f64>> {
        vector(nv, -2.0, 2.0)
    }
}
