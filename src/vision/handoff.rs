//! Hand-off of measurements from the vision thread (~60 Hz) to the 1 kHz control loop.
//!
//! Two channels with the same consumer contract — the control loop never blocks, locks or
//! allocates when it asks for the latest measurement:
//!
//! * [`mailbox`]: for real use across threads. A single-slot *latest value* mailbox built as
//!   a triple buffer over one atomic byte: the writer fills its private back buffer and swaps
//!   it with the shared middle slot; the reader swaps the middle slot with its private front
//!   buffer only when a fresh value is flagged. Both sides are wait-free (one atomic swap), no
//!   value is ever torn, and old values are overwritten rather than queued: the loop always
//!   sees the newest measurement, which is what the supervisor's watchdog expects. Chosen over
//!   `std::sync::mpsc` because a queue lets a slow consumer see stale values first and its
//!   sender allocates.
//! * [`DelayLine`]: for simulation, deterministic in simulated time. A measurement computed
//!   from a frame captured at `t_c` is pushed with its availability time `t_c + latency`;
//!   [`DelayLine::poll`] at control time `t` returns the newest measurement available by `t`.
//!   Storage is allocated once at construction; deliveries are FIFO (a late item holds back
//!   the items after it, as a real processing pipeline does).

use std::cell::UnsafeCell;
use std::sync::Arc;
use std::sync::atomic::{AtomicU8, Ordering};

use crate::Real;

const INDEX: u8 = 0b011;
const FRESH: u8 = 0b100;

struct Shared<T> {
    slots: [UnsafeCell<T>; 3],
    /// index of the middle slot, with the FRESH bit when it holds an unread value
    middle: AtomicU8,
}

// SAFETY: each slot is owned by exactly one of {writer back, middle, reader front} at any time;
// ownership moves only through the atomic swaps on `middle` (AcqRel), which order the plain
// reads and writes of the slots. `T: Send` is enough because a value is handed over, not shared.
unsafe impl<T: Send> Sync for Shared<T> {}

/// The producer side of a [`mailbox`] (the vision thread).
pub struct MailboxWriter<T> {
    shared: Arc<Shared<T>>,
    back: u8,
}

/// The consumer side of a [`mailbox`] (the control loop).
pub struct MailboxReader<T> {
    shared: Arc<Shared<T>>,
    front: u8,
}

/// A latest-value mailbox holding `initial` until the first publication.
pub fn mailbox<T: Copy + Send>(initial: T) -> (MailboxWriter<T>, MailboxReader<T>) {
    let shared = Arc::new(Shared {
        slots: [
            UnsafeCell::new(initial),
            UnsafeCell::new(initial),
            UnsafeCell::new(initial),
        ],
        middle: AtomicU8::new(1),
    });
    (
        MailboxWriter {
            shared: Arc::clone(&shared),
            back: 0,
        },
        MailboxReader { shared, front: 2 },
    )
}

impl<T: Copy + Send> MailboxWriter<T> {
    /// Publishes `value`, replacing any value not yet read. Wait-free; does not allocate.
    pub fn publish(&mut self, value: T) {
        // SAFETY: `back` is owned by the writer alone (see `Shared`).
        unsafe { *self.shared.slots[usize::from(self.back)].get() = value };
        let previous = self.shared.middle.swap(self.back | FRESH, Ordering::AcqRel);
        self.back = previous & INDEX;
    }
}

impl<T: Copy + Send> MailboxReader<T> {
    /// The newest value if one was published since the last call, else `None`.
    ///
    /// Hot path (1 kHz): wait-free, does not block, lock or allocate.
    pub fn take_fresh(&mut self) -> Option<T> {
        if self.shared.middle.load(Ordering::Acquire) & FRESH == 0 {
            return None;
        }
        let previous = self.shared.middle.swap(self.front, Ordering::AcqRel);
        self.front = previous & INDEX;
        // SAFETY: `front` is owned by the reader alone (see `Shared`).
        Some(unsafe { *self.shared.slots[usize::from(self.front)].get() })
    }

    /// The newest value published (or the initial value). Hot path: as [`Self::take_fresh`].
    pub fn latest(&mut self) -> T {
        match self.take_fresh() {
            Some(v) => v,
            // SAFETY: as above.
            None => unsafe { *self.shared.slots[usize::from(self.front)].get() },
        }
    }
}

/// The delay line is full: the consumer has not polled for `capacity` measurements.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DelayLineFull;

/// Deterministic simulated-time hand-off (see the module docs).
#[derive(Clone, Debug)]
pub struct DelayLine<T> {
    items: Vec<Option<(Real, T)>>,
    head: usize,
    len: usize,
}

impl<T: Copy> DelayLine<T> {
    /// A delay line holding at most `capacity` (≥ 1) measurements in flight.
    pub fn new(capacity: usize) -> Self {
        Self {
            items: vec![None; capacity.max(1)],
            head: 0,
            len: 0,
        }
    }

    /// Queues `value`, available from simulated time `available_at` [s]. Does not allocate.
    ///
    /// # Errors
    /// [`DelayLineFull`] when `capacity` values are already in flight (the value is dropped).
    pub fn push(&mut self, available_at: Real, value: T) -> Result<(), DelayLineFull> {
        if self.len == self.items.len() {
            return Err(DelayLineFull);
        }
        let tail = (self.head + self.len) % self.items.len();
        self.items[tail] = Some((available_at, value));
        self.len += 1;
        Ok(())
    }

    /// The newest value available at simulated time `now` [s], if any became available since
    /// the last poll; older available values are discarded. Hot path: does not allocate.
    pub fn poll(&mut self, now: Real) -> Option<T> {
        let mut newest = None;
        while self.len > 0 {
            match self.items[self.head] {
                Some((at, value)) if at <= now => {
                    newest = Some(value);
                    self.items[self.head] = None;
                    self.head = (self.head + 1) % self.items.len();
                    self.len -= 1;
                }
                _ => break,
            }
        }
        newest
    }

    /// Number of values in flight.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no value is in flight.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mailbox_returns_newest_and_only_once() {
        let (mut w, mut r) = mailbox(0_u32);
        assert_eq!(r.take_fresh(), None);
        assert_eq!(r.latest(), 0);
        w.publish(1);
        w.publish(2);
        assert_eq!(r.take_fresh(), Some(2));
        assert_eq!(r.take_fresh(), None);
        assert_eq!(r.latest(), 2);
        w.publish(3);
        assert_eq!(r.latest(), 3);
    }

    #[test]
    fn mailbox_across_threads_is_monotonic_and_untorn() {
        let (mut w, mut r) = mailbox((0_u64, 0_u64));
        let producer = std::thread::spawn(move || {
            for i in 1..=200_000_u64 {
                w.publish((i, i.wrapping_mul(0x9E37_79B9_7F4A_7C15)));
            }
        });
        let mut last = 0;
        while last < 200_000 {
            if let Some((i, check)) = r.take_fresh() {
                assert_eq!(check, i.wrapping_mul(0x9E37_79B9_7F4A_7C15), "torn value");
                assert!(i > last, "value went backwards: {i} after {last}");
                last = i;
            }
        }
        producer
            .join()
            .map_err(|_| "producer panicked")
            .unwrap_or_else(|e| panic!("{e}"));
    }

    #[test]
    fn delay_line_delivers_at_availability_time() {
        let mut d = DelayLine::new(4);
        d.push(0.020, 'a').unwrap_or_else(|_| panic!("full"));
        d.push(0.037, 'b').unwrap_or_else(|_| panic!("full"));
        assert_eq!(d.poll(0.019), None);
        assert_eq!(d.poll(0.020), Some('a'));
        assert_eq!(d.poll(0.030), None);
        assert_eq!(d.poll(0.040), Some('b'));
        assert!(d.is_empty());
        let mut e = DelayLine::new(4);
        for k in 0..4 {
            assert!(e.push(1.0 + k as Real, k).is_ok());
        }
        assert_eq!(e.push(9.0, 9), Err(DelayLineFull));
        assert_eq!(e.poll(10.0), Some(3));
    }
}
