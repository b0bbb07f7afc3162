//! The cancel request of the run under way on this thread: a caller (the
//! Python binding's Ctrl-C watcher) lends a flag for the span of a run
//! with [`scoped`], and the integrators poll it with [`requested`] every
//! [`CHECK_EVERY`] grid steps, so that even one long design stops within
//! milliseconds. No flag lent: never cancelled.

use crate::error::{Error, Rule};
use std::cell::Cell;
use std::sync::atomic::{AtomicBool, Ordering};

/// Grid steps between two polls of the flag (a power of two: the poll is a
/// mask test per step, the flag read once in this many).
pub const CHECK_EVERY: usize = 4096;

thread_local! {
    static FLAG: Cell<*const AtomicBool> = const { Cell::new(std::ptr::null()) };
}

/// Run `f` with `flag` as this thread's cancel request (the previous one
/// is put back afterwards, also on a panic).
pub fn scoped<R>(flag: &AtomicBool, f: impl FnOnce() -> R) -> R {
    struct Restore(*const AtomicBool);
    impl Drop for Restore {
        fn drop(&mut self) {
            FLAG.with(|c| c.set(self.0));
        }
    }
    let _restore = Restore(FLAG.with(|c| c.replace(flag as *const AtomicBool)));
    f()
}

/// Whether the run on this thread has been asked to stop.
#[inline]
pub fn requested() -> bool {
    FLAG.with(|c| {
        let p = c.get();
        // SAFETY: a non-null pointer was set by `scoped` from a reference
        // that outlives the closure it runs, and is reset when it returns.
        !p.is_null() && unsafe { (*p).load(Ordering::Relaxed) }
    })
}

/// Whether grid step `k` is one where the flag is polled and it is set.
#[inline(always)]
pub fn poll(k: usize) -> bool {
    k & (CHECK_EVERY - 1) == 0 && requested()
}

/// The error of a run stopped by a cancel request.
pub fn interrupted(t: f64) -> Error {
    Error::new(
        "run",
        Rule::Interrupted,
        format!(
            "the run was interrupted (Ctrl-C) at t={}",
            crate::error::num(t)
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_flag_is_seen_only_inside_its_scope() {
        let flag = AtomicBool::new(true);
        assert!(!requested());
        assert!(scoped(&flag, requested));
        assert!(!requested());
        let other = AtomicBool::new(false);
        scoped(&other, || {
            assert!(!requested());
            assert!(scoped(&flag, requested));
            assert!(!requested());
        });
    }
}
