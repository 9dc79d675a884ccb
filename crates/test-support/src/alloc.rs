//! A counting global allocator for the tests that check a per-frame
//! function allocates nothing: install [`Counting`] as the test binary's
//! `#[global_allocator]` and read [`allocations`] before and after.
//!
//! This is the workspace's one `unsafe` code (a `GlobalAlloc` impl cannot
//! be written without it); every other crate forbids `unsafe_code`.

#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

/// The system allocator, counting allocations.
#[derive(Debug, Clone, Copy, Default)]
pub struct Counting;

// SAFETY: forwards to the system allocator, only counting calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: ptr came from System.alloc with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// Allocations made through [`Counting`] so far (all threads).
pub fn allocations() -> usize {
    ALLOCATIONS.load(Ordering::Relaxed)
}
