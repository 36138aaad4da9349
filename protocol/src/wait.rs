//! Waiting on an event listener with a deadline kept to the microsecond.
//!
//! iceoryx2's `Listener::timed_wait` sets the timeout on its Unix datagram
//! socket (`SO_RCVTIMEO`), which the kernel counts in jiffies: a wait can
//! end several milliseconds after it should. A realtime tick of a few
//! milliseconds cannot afford that, so [`wait`] polls the listener's
//! descriptor (poll(2) keeps high-resolution time) and then drains it.
//!
//! iceoryx2 0.10 keeps a listener's notifications in shared memory (a
//! counting bit set) and sends one datagram per idle period to wake it; a
//! notifier racing the listener's drain can leave an id pending with no
//! datagram to wake anyone. Draining after every poll, timed out or not,
//! finds it at the latest when the wait times out: [`Waited::lost_wakeup`]
//! tells when that happened, so callers can count it.

use std::os::fd::BorrowedFd;
use std::time::Duration;

use iceoryx2::port::listener::{Listener, ListenerWaitError};
use iceoryx2::prelude::{EventActivation, FileDescriptorBased};
use rustix::event::{PollFd, PollFlags, poll};

use crate::services::Ipc;

/// What one [`wait`] found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Waited {
    /// How many notifications it drained (0: the time passed).
    pub notifications: u64,
    /// Whether the listener's descriptor woke it before the timeout.
    pub woken: bool,
}

impl Waited {
    /// Notifications were pending but nothing woke the wait: it ran to its
    /// timeout for nothing.
    pub fn lost_wakeup(&self) -> bool {
        !self.woken && self.notifications > 0
    }
}

/// Waits up to `timeout` for notifications on `listener` and hands each
/// pending one to `callback`.
pub fn wait(
    listener: &Listener<Ipc>,
    timeout: Duration,
    callback: impl FnMut(EventActivation),
) -> Result<Waited, ListenerWaitError> {
    // SAFETY: the descriptor belongs to the listener, which outlives the
    // borrow (it is only polled here).
    let fd = unsafe { BorrowedFd::borrow_raw(listener.file_descriptor().native_handle()) };
    let timeout = rustix::time::Timespec {
        tv_sec: timeout.as_secs() as i64,
        tv_nsec: i64::from(timeout.subsec_nanos()),
    };
    let mut fds = [PollFd::new(&fd, PollFlags::IN)];
    // Interrupted or failed: whatever is there is taken all the same.
    let woken = matches!(poll(&mut fds, Some(&timeout)), Ok(n) if n > 0);
    let notifications = listener.try_wait(callback)?;
    Ok(Waited {
        notifications,
        woken,
    })
}

/// Waits up to `timeout` for notifications on any of `listeners` and hands
/// each pending one to `callback` with the index of its listener. Every
/// listener is drained, woken or not (see the module's note).
pub fn wait_any(
    listeners: &[&Listener<Ipc>],
    timeout: Duration,
    mut callback: impl FnMut(usize, EventActivation),
) -> Result<Waited, ListenerWaitError> {
    // SAFETY: as in `wait`: each descriptor belongs to its listener, which
    // outlives the borrow.
    let fds: Vec<BorrowedFd<'_>> = listeners
        .iter()
        .map(|l| unsafe { BorrowedFd::borrow_raw(l.file_descriptor().native_handle()) })
        .collect();
    let mut polled: Vec<PollFd<'_>> = fds
        .iter()
        .map(|fd| PollFd::new(fd, PollFlags::IN))
        .collect();
    let timeout = rustix::time::Timespec {
        tv_sec: timeout.as_secs() as i64,
        tv_nsec: i64::from(timeout.subsec_nanos()),
    };
    let woken = matches!(poll(&mut polled, Some(&timeout)), Ok(n) if n > 0);
    let mut notifications = 0;
    for (index, listener) in listeners.iter().enumerate() {
        notifications += listener.try_wait(|a| callback(index, a))?;
    }
    Ok(Waited {
        notifications,
        woken,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Domain, Services};
    use std::time::Instant;

    #[test]
    fn a_wait_ends_on_time_or_on_a_notification() {
        let domain = Domain::unique(None, Some("pwait")).unwrap();
        let _lock = domain.create_root().unwrap();
        {
            let services = Services::new("waits", &domain.iceoryx_config(), 2).unwrap();
            let listener = services.ready_listener().unwrap();
            let notifier = services.ready_notifier().unwrap();
            let began = Instant::now();
            let quiet = wait(&listener, Duration::from_micros(1500), |_| {}).unwrap();
            assert_eq!((quiet.notifications, quiet.lost_wakeup()), (0, false));
            let waited = began.elapsed();
            assert!(waited >= Duration::from_micros(1500), "{waited:?}");
            notifier
                .notify_with_custom_event_id(iceoryx2::prelude::EventId::new(2))
                .unwrap();
            let mut ids = Vec::new();
            let woke = wait(&listener, Duration::from_secs(10), |a| {
                ids.push(a.id.as_value())
            })
            .unwrap();
            assert_eq!((woke.notifications, woke.woken, ids), (1, true, vec![2]));
        }
        domain.remove().unwrap();
    }

    #[test]
    fn a_notification_left_without_its_datagram_is_a_lost_wake_up() {
        let domain = Domain::unique(None, Some("plost")).unwrap();
        let _lock = domain.create_root().unwrap();
        {
            let services = Services::new("lost", &domain.iceoryx_config(), 2).unwrap();
            let listener = services.ready_listener().unwrap();
            let notifier = services.ready_notifier().unwrap();
            notifier
                .notify_with_custom_event_id(iceoryx2::prelude::EventId::new(1))
                .unwrap();
            // Take the datagram that would wake the listener, as a notifier
            // racing the listener's drain can: the id stays pending.
            let fd = unsafe { BorrowedFd::borrow_raw(listener.file_descriptor().native_handle()) };
            let mut buffer = [0u8; 64];
            rustix::net::recv(fd, &mut buffer, rustix::net::RecvFlags::DONTWAIT).unwrap();
            let waited = wait(&listener, Duration::from_millis(2), |_| {}).unwrap();
            assert_eq!(waited.notifications, 1);
            assert!(waited.lost_wakeup(), "{waited:?}");
        }
        domain.remove().unwrap();
    }
}
