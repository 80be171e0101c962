//! The backward search's monotone priority queue.

/// A monotone priority queue (a radix heap) for the backward search, whose
/// keys never fall below the last one taken (Dijkstra on non-negative
/// weights): non-negative finite keys compare as their bit patterns, and an
/// entry sits in the bucket of the highest bit in which it differs from the
/// last key taken, so it moves down at most 64 times. Equal keys come out in
/// no particular order (the costs do not depend on it).
pub(super) struct RadixHeap {
    last: u64,
    buckets: [Vec<(u64, u32)>; 65],
    len: usize,
}

impl RadixHeap {
    pub(super) fn new() -> RadixHeap {
        RadixHeap {
            last: 0,
            buckets: std::array::from_fn(|_| Vec::new()),
            len: 0,
        }
    }

    #[inline]
    pub(super) fn bucket(&self, bits: u64) -> usize {
        (64 - (bits ^ self.last).leading_zeros()) as usize
    }

    /// Queues `state` at `key` (finite, at least the last key taken).
    #[inline]
    pub(super) fn push(&mut self, key: f64, state: u32) {
        debug_assert!(key >= 0.0 && key.is_finite());
        let bits = key.to_bits();
        debug_assert!(bits >= self.last);
        let b = self.bucket(bits);
        self.buckets[b].push((bits, state));
        self.len += 1;
    }

    /// The entry of least key.
    pub(super) fn pop(&mut self) -> Option<(f64, u32)> {
        if self.len == 0 {
            return None;
        }
        if self.buckets[0].is_empty() {
            let i = (1..65).find(|&i| !self.buckets[i].is_empty())?;
            let moved = std::mem::take(&mut self.buckets[i]);
            self.last = moved.iter().map(|e| e.0).min().unwrap_or(self.last);
            for &(bits, state) in &moved {
                let b = self.bucket(bits);
                self.buckets[b].push((bits, state));
            }
            // Keep the bucket's capacity for the entries still to come.
            let mut moved = moved;
            moved.clear();
            self.buckets[i] = moved;
        }
        let (bits, state) = self.buckets[0].pop()?;
        self.len -= 1;
        Some((f64::from_bits(bits), state))
    }
}
