//! A cancellation flag for long computations (a leaf like `rng`): the caller keeps a
//! clone and sets it (e.g. on Ctrl-C); the long loops (IK restarts, simulation steps)
//! read it between their units of work and stop early, returning what they have.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// A shared flag; the default is a flag nobody sets (no allocation).
#[derive(Clone, Default)]
pub struct Cancel(Option<Arc<AtomicBool>>);

impl Cancel {
    /// A new flag, not set; clones share it.
    pub fn new() -> Self {
        Cancel(Some(Arc::new(AtomicBool::new(false))))
    }
    /// Asks every holder to stop.
    pub fn set(&self) {
        if let Some(f) = &self.0 {
            f.store(true, Ordering::Relaxed);
        }
    }
    /// Whether a stop was asked for.
    #[inline]
    pub fn is_set(&self) -> bool {
        self.0.as_ref().is_some_and(|f| f.load(Ordering::Relaxed))
    }
}

impl std::fmt::Debug for Cancel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Cancel({})", self.is_set())
    }
}

/// Flags compare equal: a flag is not part of the value of the options that hold it.
impl PartialEq for Cancel {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clones_share_the_flag_and_the_default_is_never_set() {
        let c = Cancel::new();
        let d = c.clone();
        assert!(!d.is_set());
        c.set();
        assert!(d.is_set());
        let never = Cancel::default();
        never.set();
        assert!(!never.is_set());
    }
}
