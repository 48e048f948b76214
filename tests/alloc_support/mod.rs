//! The counting global allocator shared by the `*_alloc` integration tests (the 1 kHz cycle
//! contract: no heap operation in the real-time path).
//!
//! `mod alloc_support;` in a test file installs it as that test binary's global allocator. It
//! counts the heap operations made on the *current thread* while a thread-local flag is set,
//! so tests running on other threads of the same binary do not disturb the count.
// Each test binary uses a different subset of these helpers.
#![allow(dead_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// What one counted closure did to the heap.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    /// Allocations and reallocations.
    pub allocations: usize,
    /// Frees.
    pub frees: usize,
    /// Bytes requested by the allocations and reallocations.
    pub bytes: usize,
}

impl Counts {
    /// Every heap operation: allocations, reallocations and frees.
    pub fn heap_operations(&self) -> usize {
        self.allocations + self.frees
    }
}

struct Counting;

thread_local! {
    static ARMED: Cell<bool> = const { Cell::new(false) };
    static COUNTS: Cell<Counts> = const {
        Cell::new(Counts { allocations: 0, frees: 0, bytes: 0 })
    };
}

fn note(allocation: bool, bytes: usize) {
    // `try_with`: the allocator also runs while thread-locals are being torn down.
    let _ = ARMED.try_with(|armed| {
        if armed.get() {
            let _ = COUNTS.try_with(|c| {
                let mut n = c.get();
                if allocation {
                    n.allocations += 1;
                    n.bytes += bytes;
                } else {
                    n.frees += 1;
                }
                c.set(n);
            });
        }
    });
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note(true, layout.size());
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        note(false, 0);
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note(true, new_size);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Runs `f` with the counter armed on this thread; its result and what it did to the heap.
pub fn count<R>(f: impl FnOnce() -> R) -> (R, Counts) {
    COUNTS.with(|c| c.set(Counts::default()));
    ARMED.with(|a| a.set(true));
    let r = f();
    ARMED.with(|a| a.set(false));
    (r, COUNTS.with(Cell::get))
}

/// Allocations and reallocations made by `f` on this thread.
pub fn allocations<R>(f: impl FnOnce() -> R) -> usize {
    count(f).1.allocations
}

/// Every heap operation (allocations, reallocations, frees) made by `f` on this thread.
pub fn heap_operations<R>(f: impl FnOnce() -> R) -> usize {
    count(f).1.heap_operations()
}

/// The counter is not blind: every `*_alloc` test binary that uses this module runs this test,
/// so its "no allocation" assertions could fail.
#[test]
fn the_counter_counts() {
    let ((), c) = count(|| drop(std::hint::black_box(vec![1u8; 16])));
    assert_eq!(c.allocations, 1);
    assert_eq!(c.frees, 1);
    assert_eq!(c.bytes, 16);
    assert_eq!(allocations(|| drop(std::hint::black_box(vec![1u8; 64]))), 1);
    assert!(heap_operations(|| drop(std::hint::black_box(Vec::<u8>::with_capacity(16)))) >= 1);
}
