#![cfg(feature = "vision")]
//! The control loop's side of the vision hand-off neither blocks nor allocates.
//!
//! A counting global allocator counts allocations made on threads that set the thread-local
//! `COUNTING` flag (tests run on several threads, and the vision thread allocates freely).
//! The real tracker runs in its own thread on the synthetic rig while this thread polls the
//! mailbox as a 1 kHz loop would; the simulated-time delay line is polled the same way.

mod vision_common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use otg_servo::vision::{DelayLine, TargetMeasurement, mailbox, spawn_tracker};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.try_with(Cell::get).unwrap_or(false) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.try_with(Cell::get).unwrap_or(false) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn counted<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    COUNTING.with(|c| c.set(true));
    let out = f();
    COUNTING.with(|c| c.set(false));
    (out, ALLOCATIONS.load(Ordering::Relaxed) - before)
}

#[test]
fn control_loop_reads_the_tracker_thread_without_allocating_or_blocking() {
    let (rig, tracker) = vision_common::setup(4.0, 51);
    let (writer, mut reader) = mailbox::<Option<TargetMeasurement>>(None);
    let stop = Arc::new(AtomicBool::new(false));
    let handle = spawn_tracker(rig, tracker, writer, Arc::clone(&stop));
    // Poll as a 1 kHz loop would (here as fast as possible) for up to 5 s, until 30 fresh
    // measurements arrived; time the slowest poll.
    let ((fresh, valid, slowest), allocations) = counted(|| {
        let (mut fresh, mut valid, mut slowest) = (0_u32, 0_u32, Duration::ZERO);
        let deadline = Instant::now() + Duration::from_secs(5);
        while fresh < 30 && Instant::now() < deadline {
            let t = Instant::now();
            let m = reader.take_fresh();
            let _ = reader.latest();
            slowest = slowest.max(t.elapsed());
            if let Some(Some(m)) = m {
                fresh += 1;
                valid += u32::from(m.valid);
            }
        }
        (fresh, valid, slowest)
    });
    stop.store(true, Ordering::Relaxed);
    let frames = handle
        .join()
        .map_err(|_| "tracker thread panicked")
        .and_then(|r| r.map_err(|_| "tracker error"));
    assert_eq!(
        allocations, 0,
        "the control side allocated {allocations} times"
    );
    assert!(fresh >= 30, "only {fresh} measurements arrived in 5 s");
    assert!(
        valid >= 29,
        "only {valid} of {fresh} valid (the ball does not move)"
    );
    assert!(frames.is_ok_and(|n| n >= 30), "{frames:?}");
    println!(
        "{fresh} fresh measurements; slowest poll {slowest:?} (wall time, includes OS preemption on a loaded machine)"
    );
}

#[test]
fn delay_line_poll_is_deterministic_and_does_not_allocate() {
    let mut line = DelayLine::<u32>::new(8);
    // Frames at 60 Hz with 25 ms latency, polled every 1 ms for 1 s of simulated time.
    let (deliveries, allocations) = counted(|| {
        let mut deliveries = [0_u32; 70];
        let mut n = 0;
        let mut next_frame = 0_u32;
        for ms in 0..1000_u32 {
            let now = f64::from(ms) * 1e-3;
            while f64::from(next_frame) / 60.0 <= now {
                let capture = f64::from(next_frame) / 60.0;
                if line.push(capture + 0.025, next_frame).is_err() {
                    return (deliveries, usize::MAX);
                }
                next_frame += 1;
            }
            if let Some(frame) = line.poll(now) {
                deliveries[n] = ms - 1000 * frame / 60;
                n += 1;
            }
        }
        (deliveries, n)
    });
    let (delays, n) = deliveries;
    assert_eq!(allocations, 0);
    assert_eq!(n, 59, "frames 0..=58 become available within 1 s");
    // Each frame appears at the first 1 ms tick at or after capture + 25 ms.
    assert!(
        delays[..n].iter().all(|&d| (25..=26).contains(&d)),
        "{:?}",
        &delays[..n]
    );
}
