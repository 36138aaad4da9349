//! Waiting on an event listener with a deadline kept to the microsecond.
//!
//! iceoryx2's `Listener::timed_wait` sets the timeout on its Unix datagram
//! socket (`SO_RCVTIMEO`), which the kernel counts in jiffies: a wait can
//! end several milliseconds after it should. A realtime tick of a few
//! milliseconds cannot afford that, so [`wait`] polls the listener's
//! descriptor (poll(2) keeps high-resolution time) and then drains it.

use std::os::fd::BorrowedFd;
use std::time::Duration;

use iceoryx2::port::listener::{Listener, ListenerWaitError};
use iceoryx2::prelude::{EventActivation, FileDescriptorBased};
use rustix::event::{PollFd, PollFlags, poll};

use crate::services::Ipc;

/// Waits up to `timeout` for notifications on `listener`; hands each to
/// `callback` and returns how many there were (0: the time passed).
pub fn wait(
    listener: &Listener<Ipc>,
    timeout: Duration,
    callback: impl FnMut(EventActivation),
) -> Result<u64, ListenerWaitError> {
    // SAFETY: the descriptor belongs to the listener, which outlives the
    // borrow (it is only polled here).
    let fd = unsafe { BorrowedFd::borrow_raw(listener.file_descriptor().native_handle()) };
    let timeout = rustix::time::Timespec {
        tv_sec: timeout.as_secs() as i64,
        tv_nsec: i64::from(timeout.subsec_nanos()),
    };
    let mut fds = [PollFd::new(&fd, PollFlags::IN)];
    // Interrupted or failed: whatever is there is taken all the same.
    let _ = poll(&mut fds, Some(&timeout));
    listener.try_wait(callback)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Domain, Services};
    use std::time::Instant;

    #[test]
    fn a_wait_ends_on_time_or_on_a_notification() {
        let domain = Domain::unique(None, Some("pwait")).unwrap();
        domain.create_root().unwrap();
        {
            let services = Services::new("waits", &domain.iceoryx_config(), 2).unwrap();
            let listener = services.ready_listener().unwrap();
            let notifier = services.ready_notifier().unwrap();
            let began = Instant::now();
            assert_eq!(
                wait(&listener, Duration::from_micros(1500), |_| {}).unwrap(),
                0
            );
            let waited = began.elapsed();
            assert!(waited >= Duration::from_micros(1500), "{waited:?}");
            notifier
                .notify_with_custom_event_id(iceoryx2::prelude::EventId::new(2))
                .unwrap();
            let mut ids = Vec::new();
            let n = wait(&listener, Duration::from_secs(10), |a| {
                ids.push(a.id.as_value())
            })
            .unwrap();
            assert_eq!((n, ids), (1, vec![2]));
        }
        domain.remove().unwrap();
    }
}
