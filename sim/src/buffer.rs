//! The sensed data on the link (`docs/model.md` §29): the UAV produces `Γ_c δ` bit/Hz of data
//! each slot (the paper's rate requirement is the production rate); a slot carries up to its
//! realized rate times `δ`, oldest data first, and what it cannot carry waits in a buffer for
//! later slots. An outage slot is then a delay, not a loss, as long as the buffer empties.
//!
//! ```
//! use sim::buffer::DataBuffer;
//!
//! let mut b = DataBuffer::default();
//! b.slot(1, 13.0, 13.0); // the requirement exactly
//! b.slot(2, 13.0, 13.0 * 0.4); // an outage: 60% of the slot's data waits
//! assert!((b.backlog() - 7.8).abs() < 1e-9);
//! b.slot(3, 13.0, 13.0 * 1.8); // a good slot sends it
//! assert_eq!(b.backlog(), 0.0);
//! assert_eq!(b.longest_delay(), 1); // slot 2's data left a slot late
//! ```

use serde::Serialize;
use std::collections::VecDeque;

/// Below this backlog (bit/Hz) the buffer counts as empty (a rate at exactly Γ_c, rounded).
pub const EMPTY: f64 = 1e-9;

/// FIFO of the data produced per slot and not yet delivered.
#[derive(Debug, Clone, Default)]
pub struct DataBuffer {
    /// (slot produced, bit/Hz left), oldest first.
    queue: VecDeque<(usize, f64)>,
    produced: f64,
    delivered: f64,
    largest: f64,
    longest_delay: usize,
}

/// What one slot did to the buffer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BufferSlot {
    /// Data produced in the slot (bit/Hz).
    pub produced: f64,
    /// Data delivered in the slot, old and new (bit/Hz).
    pub delivered: f64,
    /// What waits after the slot (bit/Hz).
    pub backlog: f64,
}

impl DataBuffer {
    /// Slot `t`: `produced` bit/Hz join the queue, then the link carries up to `capacity` bit/Hz
    /// (the slot's realized rate times `δ`), oldest first.
    pub fn slot(&mut self, t: usize, produced: f64, capacity: f64) -> BufferSlot {
        if produced > 0.0 {
            self.queue.push_back((t, produced));
            self.produced += produced;
        }
        let mut room = capacity.max(0.0);
        let mut delivered = 0.0;
        while room > 0.0 {
            let Some(front) = self.queue.front_mut() else {
                break;
            };
            let sent = front.1.min(room);
            front.1 -= sent;
            room -= sent;
            delivered += sent;
            if front.1 <= EMPTY {
                self.longest_delay = self.longest_delay.max(t - front.0);
                self.queue.pop_front();
            }
        }
        self.delivered += delivered;
        let backlog = self.backlog();
        self.largest = self.largest.max(backlog);
        BufferSlot {
            produced,
            delivered,
            backlog,
        }
    }

    /// Data waiting (bit/Hz).
    pub fn backlog(&self) -> f64 {
        let b: f64 = self.queue.iter().map(|q| q.1).sum();
        if b <= EMPTY { 0.0 } else { b }
    }

    /// Whether nothing waits.
    pub fn is_empty(&self) -> bool {
        self.backlog() == 0.0
    }

    /// Data produced so far (bit/Hz).
    pub fn produced(&self) -> f64 {
        self.produced
    }

    /// Data delivered so far (bit/Hz).
    pub fn delivered(&self) -> f64 {
        self.delivered
    }

    /// Largest backlog after any slot (bit/Hz).
    pub fn largest_backlog(&self) -> f64 {
        self.largest
    }

    /// Most slots any delivered data waited, counting data still waiting at slot `now`.
    pub fn longest_delay_at(&self, now: usize) -> usize {
        let waiting = self.queue.front().map_or(0, |q| now - q.0);
        self.longest_delay.max(waiting)
    }

    /// Most slots any delivered data waited.
    pub fn longest_delay(&self) -> usize {
        self.longest_delay
    }
}

/// The data of a run in `summary.json` (bit/Hz: the link's rate times the slot's length).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct DataReport {
    /// Produced: `Γ_c δ` per mission slot.
    pub produced: f64,
    /// Delivered by the end.
    pub delivered: f64,
    /// Delivered over produced (1 with nothing produced).
    pub delivered_fraction: f64,
    /// Every bit delivered by the end.
    pub all_delivered: bool,
    /// Largest backlog after a slot.
    pub largest_backlog: f64,
    /// Most slots a bit waited (data still waiting counts to the run's end).
    pub longest_delay_slots: usize,
    /// Slots at the end point spent sending what was left.
    pub drain_slots: usize,
    /// The most the loop would spend so.
    pub max_drain_slots: usize,
}

impl DataReport {
    /// The report of `buffer` at the end of a run of `slots` slots, `drain` of them at the end
    /// point (at most `max_drain`).
    pub fn of(buffer: &DataBuffer, drain: usize, slots: usize, max_drain: usize) -> DataReport {
        let produced = buffer.produced();
        DataReport {
            produced,
            delivered: buffer.delivered(),
            delivered_fraction: if produced > 0.0 {
                buffer.delivered() / produced
            } else {
                1.0
            },
            all_delivered: buffer.is_empty(),
            largest_backlog: buffer.largest_backlog(),
            longest_delay_slots: buffer.longest_delay_at(slots),
            drain_slots: drain,
            max_drain_slots: max_drain,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn data_leaves_oldest_first_and_nothing_is_lost_or_made() {
        let mut b = DataBuffer::default();
        let rates = [13.0, 0.0, 0.0, 5.0, 20.0, 20.0, 20.0, 13.0];
        for (i, r) in rates.iter().enumerate() {
            let s = b.slot(i + 1, 13.0, *r);
            assert!(s.delivered <= r + 1e-12);
            assert!((b.produced() - b.delivered() - b.backlog()).abs() < 1e-9);
        }
        // 104 produced; 13 + 5 + 20 + 20 + 20 + 13 = 91 carried at most.
        assert!((b.produced() - 104.0).abs() < 1e-12);
        assert!((b.delivered() - 91.0).abs() < 1e-9, "{}", b.delivered());
        assert!((b.backlog() - 13.0).abs() < 1e-9);
        assert!((b.largest_backlog() - 34.0).abs() < 1e-9);
        // Slot 2's data left in slot 5; slot 3's in slot 6: three slots late.
        assert_eq!(b.longest_delay(), 3);
        assert_eq!(b.longest_delay_at(8), 3);
        assert_eq!(b.longest_delay_at(12), 4, "slot 8's data still waits at 12");
    }
}
