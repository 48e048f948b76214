//! The supervisor's event log: a preallocated ring buffer of verdict switches.
//!
//! [`Supervisor::update`](super::Supervisor::update) only writes a `Copy` record into a slot
//! sized at construction (no allocation, formatting or locking); the application reads the
//! events outside the 1 kHz path with [`EventLog::pop`] and formats them there. When the reader
//! falls behind, the oldest events are overwritten and counted in [`EventLog::overwritten`].

use super::supervisor::Verdict;
use crate::Real;

/// One switch of the supervisor's verdict.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Event {
    /// Control-clock time of the cycle in which the switch happened [s].
    pub time: Real,
    /// Verdict before the switch.
    pub from: Verdict,
    /// Verdict after the switch (its reason says why).
    pub to: Verdict,
}

/// Fixed-capacity FIFO of [`Event`]s.
#[derive(Clone, Debug)]
pub struct EventLog {
    slots: Vec<Event>,
    head: usize,
    len: usize,
    overwritten: u64,
}

impl EventLog {
    /// A log holding up to `capacity` (at least 1) events.
    pub fn with_capacity(capacity: usize) -> Self {
        let blank = Event {
            time: 0.0,
            from: Verdict::Tracking,
            to: Verdict::Tracking,
        };
        Self {
            slots: vec![blank; capacity.max(1)],
            head: 0,
            len: 0,
            overwritten: 0,
        }
    }

    /// Appends an event, overwriting the oldest when full. Hot-path safe.
    #[inline]
    pub fn push(&mut self, event: Event) {
        let cap = self.slots.len();
        let tail = (self.head + self.len) % cap;
        self.slots[tail] = event;
        if self.len == cap {
            self.head = (self.head + 1) % cap;
            self.overwritten += 1;
        } else {
            self.len += 1;
        }
    }

    /// Removes and returns the oldest event.
    pub fn pop(&mut self) -> Option<Event> {
        if self.len == 0 {
            return None;
        }
        let e = self.slots[self.head];
        self.head = (self.head + 1) % self.slots.len();
        self.len -= 1;
        Some(e)
    }

    /// Number of unread events.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when no event is unread.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Number of events lost because the reader fell behind.
    pub fn overwritten(&self) -> u64 {
        self.overwritten
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::target::supervisor::FaultReason;

    #[test]
    fn ring_keeps_the_newest_and_counts_the_lost() {
        let mut log = EventLog::with_capacity(2);
        for i in 0..3 {
            log.push(Event {
                time: i as Real,
                from: Verdict::Tracking,
                to: Verdict::Safe(FaultReason::Stale),
            });
        }
        assert_eq!(log.len(), 2);
        assert_eq!(log.overwritten(), 1);
        assert_eq!(log.pop().map(|e| e.time), Some(1.0));
        assert_eq!(log.pop().map(|e| e.time), Some(2.0));
        assert_eq!(log.pop(), None);
        assert!(log.is_empty());
    }
}
