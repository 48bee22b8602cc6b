//! A bounded memo of solved conic programs, for runs that plan many scenarios sharing
//! subproblems: `sim findings` plans each layout under several settings, and a setting that
//! does not enter a subproblem leaves its data bit for bit the same (a P3 iterate that no link
//! constraint binds, a P6 slot of a hover that a larger Z leaves alone).
//!
//! It is off unless a caller holds a [`MemoGuard`] ([`crate::share_solves`]). A problem is
//! looked up by its whole data, every coefficient's bits, its cones and its tolerances, never
//! by a hash alone, and Clarabel is deterministic, so a hit returns exactly what solving would:
//! plans do not change, on any thread. What is kept is bounded by a byte budget, the least
//! recently used problem leaving first.

use std::collections::{HashMap, VecDeque};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard};

/// The budget the studies give the memo (`sim findings`, `sim sweep`): a findings run solves
/// about a third of its problems more than once, most of them again within a few thousand
/// solves, and a problem with its solution takes about 12 kB, so 128 MiB holds about ten
/// thousand.
pub const STUDY_BUDGET_BYTES: usize = 128 << 20;

/// How the memo fared since it was last turned on.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MemoStats {
    /// Solves answered from the memo.
    pub hits: u64,
    /// Solves that went to the solver.
    pub misses: u64,
    /// Problems dropped to stay within the budget.
    pub evicted: u64,
    /// Bytes kept now (keys and values).
    pub bytes: usize,
}

impl MemoStats {
    /// The share of solves answered from the memo (0 when there were none).
    pub fn hit_rate(&self) -> f64 {
        let all = self.hits + self.misses;
        if all == 0 {
            0.0
        } else {
            self.hits as f64 / all as f64
        }
    }
}

/// A problem's whole data as words, with a hash of them computed once, outside the lock.
pub(crate) struct Key {
    words: Box<[u64]>,
    hash: u64,
}

impl Key {
    /// The key of these words.
    pub(crate) fn new(words: Vec<u64>) -> Self {
        // A multiply-rotate mix per word: fast, and the map compares the words on a match.
        let hash = words.iter().fold(words.len() as u64, |h, &w| {
            (h.rotate_left(5) ^ w).wrapping_mul(0x517c_c1b7_2722_0a95)
        });
        Self {
            words: words.into_boxed_slice(),
            hash,
        }
    }
}

/// A kept value, its key, its size and when it was last used.
struct Entry<V> {
    words: Box<[u64]>,
    value: V,
    bytes: usize,
    used: u64,
}

struct State<V> {
    /// Entries by their key's hash (a bucket holds the rare keys whose hashes agree).
    map: HashMap<u64, Vec<Entry<V>>>,
    /// `(hash, use)` by when each key was used: a key used again is queued again, and its older
    /// place is skipped when it reaches the front (least recently used first, without a search).
    order: VecDeque<(u64, u64)>,
    clock: u64,
    budget: usize,
    stats: MemoStats,
}

impl<V> State<V> {
    fn find(&mut self, key: &Key) -> Option<&mut Entry<V>> {
        self.map
            .get_mut(&key.hash)?
            .iter_mut()
            .find(|e| e.words == key.words)
    }
}

/// A memo shared by every thread, keyed by a problem's data as words.
pub(crate) struct Shared<V> {
    holders: AtomicUsize,
    state: Mutex<Option<State<V>>>,
}

/// Keeps a memo on while held; the last guard dropped empties it.
pub struct MemoGuard {
    memo: &'static dyn Toggle,
}

impl MemoGuard {
    /// How the memo fared since it was turned on.
    pub fn stats(&self) -> MemoStats {
        self.memo.stats()
    }
}

impl Drop for MemoGuard {
    fn drop(&mut self) {
        self.memo.release();
    }
}

impl std::fmt::Debug for MemoGuard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MemoGuard")
            .field("stats", &self.stats())
            .finish()
    }
}

trait Toggle: Sync {
    fn release(&self);
    fn stats(&self) -> MemoStats;
}

impl<V: Clone + Send> Shared<V> {
    /// An empty memo, off.
    pub(crate) const fn new() -> Self {
        Self {
            holders: AtomicUsize::new(0),
            state: Mutex::new(None),
        }
    }

    fn lock(&self) -> MutexGuard<'_, Option<State<V>>> {
        // Nothing panics while the lock is held (an allocation failure aborts), so a poisoned
        // lock can only come from a caller's panic elsewhere: the map is still consistent.
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Turns the memo on with a budget of `budget_bytes` (the largest of the holders'), until
    /// the returned guard and every other one are dropped.
    pub(crate) fn enable(&'static self, budget_bytes: usize) -> MemoGuard {
        let mut state = self.lock();
        self.holders.fetch_add(1, Ordering::SeqCst);
        match state.as_mut() {
            Some(s) => s.budget = s.budget.max(budget_bytes),
            None => {
                *state = Some(State {
                    map: HashMap::new(),
                    order: VecDeque::new(),
                    clock: 0,
                    budget: budget_bytes,
                    stats: MemoStats::default(),
                })
            }
        }
        MemoGuard { memo: self }
    }

    /// Whether anyone holds the memo on (a relaxed read: cheap on every solve).
    pub(crate) fn is_on(&self) -> bool {
        self.holders.load(Ordering::Relaxed) > 0
    }

    /// The value kept for `key`, counting a hit.
    pub(crate) fn get(&self, key: &Key) -> Option<V> {
        let mut state = self.lock();
        let s = state.as_mut()?;
        s.clock += 1;
        let used = s.clock;
        let e = s.find(key)?;
        e.used = used;
        let v = e.value.clone();
        s.order.push_back((key.hash, used));
        s.stats.hits += 1;
        // The queue holds a place per use: compact it when stale places outnumber the keys
        // (about one per hash: keys whose hashes agree are rare).
        if s.order.len() > 2 * s.map.len() + 1024 {
            let map = &s.map;
            s.order.retain(|(h, t)| {
                map.get(h)
                    .is_some_and(|bucket| bucket.iter().any(|e| e.used == *t))
            });
        }
        Some(v)
    }

    /// Keeps `value` (of about `value_bytes`) for `key`, counting a miss, and drops the least
    /// recently used problems until the memo is within its budget. Nothing is kept while the
    /// memo is off.
    pub(crate) fn put(&self, key: Key, value: V, value_bytes: usize) {
        let mut state = self.lock();
        let Some(s) = state.as_mut() else {
            return;
        };
        s.stats.misses += 1;
        // The key, the value and about 128 bytes of bookkeeping (the map's slot, the queue's
        // places).
        let bytes = key.words.len() * 8 + value_bytes + 128;
        // Two threads may solve the same problem at once: the first one kept stays.
        if bytes > s.budget || s.find(&key).is_some() {
            return;
        }
        s.clock += 1;
        let used = s.clock;
        s.map.entry(key.hash).or_default().push(Entry {
            words: key.words,
            value,
            bytes,
            used,
        });
        s.order.push_back((key.hash, used));
        s.stats.bytes += bytes;
        while s.stats.bytes > s.budget {
            let Some((h, t)) = s.order.pop_front() else {
                break;
            };
            let Some(bucket) = s.map.get_mut(&h) else {
                continue;
            };
            let Some(i) = bucket.iter().position(|e| e.used == t) else {
                continue;
            };
            let e = bucket.swap_remove(i);
            if bucket.is_empty() {
                s.map.remove(&h);
            }
            s.stats.bytes -= e.bytes;
            s.stats.evicted += 1;
        }
    }
}

impl<V: Clone + Send> Toggle for Shared<V> {
    fn release(&self) {
        let mut state = self.lock();
        if self.holders.fetch_sub(1, Ordering::SeqCst) == 1 {
            *state = None;
        }
    }

    fn stats(&self) -> MemoStats {
        self.lock().as_ref().map(|s| s.stats).unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_memo_keeps_nothing_while_off_and_forgets_when_the_last_guard_drops() {
        static M: Shared<u32> = Shared::new();
        M.put(Key::new(vec![1]), 7, 4);
        assert!(!M.is_on());
        assert_eq!(M.get(&Key::new(vec![1])), None);
        let a = M.enable(1 << 20);
        let b = M.enable(1 << 10);
        M.put(Key::new(vec![1]), 7, 4);
        assert_eq!(M.get(&Key::new(vec![1])), Some(7));
        // The key is the whole data: a different word is a different problem.
        assert_eq!(M.get(&Key::new(vec![2])), None);
        assert_eq!(M.get(&Key::new(vec![1, 0])), None);
        drop(a);
        assert!(M.is_on(), "one guard is still held");
        assert_eq!(M.get(&Key::new(vec![1])), Some(7));
        assert_eq!(b.stats().hits, 2);
        assert_eq!(b.stats().misses, 1);
        drop(b);
        assert!(!M.is_on());
        let c = M.enable(1 << 20);
        assert_eq!(
            M.get(&Key::new(vec![1])),
            None,
            "emptied when the last guard dropped"
        );
        assert_eq!(c.stats(), MemoStats::default());
    }

    #[test]
    fn the_least_recently_used_problems_leave_first_to_keep_the_budget() {
        static M: Shared<u32> = Shared::new();
        // Each entry: one key word (8 bytes), 8 bytes of value and 128 of bookkeeping; room
        // for three.
        let g = M.enable(3 * 144);
        for k in 0..3u64 {
            M.put(Key::new(vec![k]), k as u32, 8);
        }
        // Key 0 used again: key 1 is now the least recently used.
        assert_eq!(M.get(&Key::new(vec![0])), Some(0));
        for k in 3..5u64 {
            M.put(Key::new(vec![k]), k as u32, 8);
        }
        assert_eq!(M.get(&Key::new(vec![1])), None);
        assert_eq!(M.get(&Key::new(vec![2])), None);
        assert_eq!(M.get(&Key::new(vec![0])), Some(0));
        assert_eq!(M.get(&Key::new(vec![3])), Some(3));
        assert_eq!(M.get(&Key::new(vec![4])), Some(4));
        let s = g.stats();
        assert_eq!((s.evicted, s.bytes), (2, 3 * 144));
        // One larger than the whole budget is not kept (and evicts nothing).
        M.put(Key::new(vec![9; 100]), 9, 8);
        assert_eq!(M.get(&Key::new(vec![9; 100])), None);
        assert_eq!(g.stats().evicted, 2);
    }

    #[test]
    fn a_plan_answered_from_the_memo_is_the_plan_solved_afresh() {
        let mut s = scenarios::builtin("paper-default").unwrap().scenario;
        s.params.gamma_c = 12.0;
        let json = |m: &crate::Mission| {
            let mut plan = m.plan.clone();
            plan.solve_ms = Default::default();
            serde_json::to_string(&plan).unwrap()
        };
        let fresh = json(&crate::plan(&s).unwrap());
        let memo = crate::share_solves(STUDY_BUDGET_BYTES);
        let filled = json(&crate::plan(&s).unwrap());
        let before = memo.stats();
        let answered = json(&crate::plan(&s).unwrap());
        let after = memo.stats();
        assert_eq!(filled, fresh);
        assert_eq!(answered, fresh);
        // Other tests of this process solve through the memo while it is on, so only that the
        // repeat was answered from it is checked here; `share_solves`'s doctest, a process of
        // its own, checks that every solve of the repeat was.
        assert!(before.misses > 100, "{before:?}");
        assert!(after.hits >= before.hits + 100, "{before:?} then {after:?}");
    }
}
