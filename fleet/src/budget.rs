//! A cap on the bytes of ingest queries held at once (taken from Zenoh,
//! not yet answered). Why: without one, a flood of large records grows the
//! learner's memory with the bytes in flight. The Zenoh callback that
//! takes a query waits here while the cap is reached, which stops Zenoh
//! reading that link: the senders are slowed by TCP, the learner's memory
//! stays at the cap plus what Zenoh itself buffers.

use std::sync::{Arc, Condvar, Mutex};

/// The shared byte cap; [`Budget::acquire`] hands out [`Permit`]s.
#[derive(Debug)]
pub struct Budget {
    cap: u64,
    used: Mutex<u64>,
    freed: Condvar,
}

/// Bytes held until dropped.
#[derive(Debug)]
pub struct Permit {
    budget: Arc<Budget>,
    bytes: u64,
}

impl Budget {
    /// A budget of `cap` bytes (at least 1, so one query always passes).
    pub fn new(cap: u64) -> Arc<Self> {
        Arc::new(Self {
            cap: cap.max(1),
            used: Mutex::new(0),
            freed: Condvar::new(),
        })
    }

    /// Waits (blocking the thread) until `bytes` fit; a single query larger
    /// than the cap takes the whole cap, so it still passes, alone.
    pub fn acquire(self: &Arc<Self>, bytes: u64) -> Permit {
        let bytes = bytes.min(self.cap);
        let mut used = self.used.lock().unwrap_or_else(|p| p.into_inner());
        while *used + bytes > self.cap {
            used = self.freed.wait(used).unwrap_or_else(|p| p.into_inner());
        }
        *used += bytes;
        Permit {
            budget: Arc::clone(self),
            bytes,
        }
    }

    /// Bytes held by live permits now (for the in-flight gauge).
    pub fn used(&self) -> u64 {
        *self.used.lock().unwrap_or_else(|p| p.into_inner())
    }
}

impl Drop for Permit {
    fn drop(&mut self) {
        let mut used = self.budget.used.lock().unwrap_or_else(|p| p.into_inner());
        *used -= self.bytes;
        self.budget.freed.notify_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn a_full_budget_blocks_until_bytes_are_freed() {
        let b = Budget::new(100);
        let p1 = b.acquire(60);
        let big = b.acquire(0);
        assert_eq!(b.used(), 60);
        let b2 = Arc::clone(&b);
        let (tx, rx) = std::sync::mpsc::channel();
        let t = std::thread::spawn(move || {
            let p = b2.acquire(500); // capped to 100: waits for everything
            tx.send(b2.used()).unwrap();
            drop(p);
        });
        // The waiter cannot get in while 60 bytes are held.
        assert!(rx.recv_timeout(Duration::from_millis(200)).is_err());
        drop((p1, big));
        assert_eq!(rx.recv_timeout(Duration::from_secs(10)).unwrap(), 100);
        t.join().unwrap();
        assert_eq!(b.used(), 0);
    }
}
