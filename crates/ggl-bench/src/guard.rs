//! A failure in one benchmark worker stays that worker's: a panic in a sampler becomes the
//! case's error, and the locks the workers share are never left unusable by it.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::{Mutex, MutexGuard, PoisonError};

use crate::{BenchError, Result};

/// Lock `m`, also when another worker panicked while holding it: the data behind the bench's
/// locks (finished results, the first error) is whole between its updates.
pub(crate) fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// The inner value of `m`, poisoned or not.
pub(crate) fn into_inner<T>(m: Mutex<T>) -> T {
    m.into_inner().unwrap_or_else(PoisonError::into_inner)
}

/// Run `f`, turning a panic into an error that names `what` and carries the panic's message.
pub(crate) fn catch_panic<T>(what: &str, f: impl FnOnce() -> Result<T>) -> Result<T> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|payload| {
        let message = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "no message".into());
        Err(BenchError::Panicked {
            what: what.to_string(),
            message,
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_an_error_and_a_poisoned_lock_still_opens() {
        let r: Result<()> = catch_panic("the sampler on shape-7", || panic!("index 9 of 4"));
        let e = r.unwrap_err().to_string();
        assert!(
            e.contains("the sampler on shape-7 panicked: index 9 of 4"),
            "{e}"
        );
        assert_eq!(catch_panic("ok", || Ok(3)).unwrap(), 3);

        let m = Mutex::new(vec![1]);
        let _ = std::thread::scope(|s| {
            s.spawn(|| {
                let _g = m.lock().unwrap();
                panic!("worker dies holding the lock");
            })
            .join()
        });
        assert!(m.is_poisoned());
        lock(&m).push(2);
        assert_eq!(into_inner(m), vec![1, 2]);
    }
}
