//! What a long plan is doing, for a display: the planner names each phase as it starts, with
//! the number of steps it will take, and counts the steps as they finish (from any thread).
//! The planner itself never prints; `sim` shows the phases on a terminal (and nothing in a
//! pipe), tests and studies pass [`Silent`].

/// A receiver of the planner's progress. Called from rayon's worker threads.
pub trait Progress: Sync {
    /// A phase starts: `name` says what it does (`"P3 refinement"`), `total` how many steps it
    /// takes (0 when not known).
    fn phase(&self, name: &str, total: usize);
    /// `n` more steps of the current phase are done.
    fn advance(&self, n: usize);
}

/// Progress that goes nowhere.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Progress for Silent {
    fn phase(&self, _name: &str, _total: usize) {}
    fn advance(&self, _n: usize) {}
}

#[cfg(test)]
pub(crate) mod record {
    //! A [`Progress`] that records what it was told, for tests.
    use super::Progress;
    use std::sync::Mutex;

    /// Every phase with its total and the steps counted in it.
    #[derive(Debug, Default)]
    pub(crate) struct Recorder(pub(crate) Mutex<Vec<(String, usize, usize)>>);

    impl Progress for Recorder {
        fn phase(&self, name: &str, total: usize) {
            self.0
                .lock()
                .expect("not poisoned")
                .push((name.to_string(), total, 0));
        }
        fn advance(&self, n: usize) {
            if let Some(last) = self.0.lock().expect("not poisoned").last_mut() {
                last.2 += n;
            }
        }
    }
}
