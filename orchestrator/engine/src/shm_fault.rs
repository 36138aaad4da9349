//! The orchestrator's own SIGBUS, turned into an error. A write to a
//! shared-memory page that a full tmpfs cannot give raises SIGBUS, which
//! would kill the orchestrator with no word and leave the run's files
//! behind. The handler maps a private zero page over the faulting one (the
//! write goes on, into memory nobody reads) and raises a flag that the
//! run's loops poll: the run then stops and cleans up as for any error.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

static FAULTED: AtomicBool = AtomicBool::new(false);
static PAGE: AtomicUsize = AtomicUsize::new(4096);

/// Installs the handler (once per process; later calls do nothing).
pub fn install() {
    static INSTALLED: std::sync::Once = std::sync::Once::new();
    INSTALLED.call_once(|| {
        // SAFETY: sysconf and sigaction with a handler that only makes
        // async-signal-safe system calls and touches atomics.
        unsafe {
            let page = libc::sysconf(libc::_SC_PAGESIZE);
            if page > 0 {
                PAGE.store(page as usize, Ordering::Relaxed);
            }
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = on_sigbus as *const () as usize;
            action.sa_flags = libc::SA_SIGINFO;
            libc::sigemptyset(&mut action.sa_mask);
            libc::sigaction(libc::SIGBUS, &action, std::ptr::null_mut());
        }
    });
}

/// Whether a SIGBUS was caught since the process started.
pub fn faulted() -> bool {
    FAULTED.load(Ordering::Relaxed)
}

extern "C" fn on_sigbus(_: libc::c_int, info: *mut libc::siginfo_t, _: *mut libc::c_void) {
    let page = PAGE.load(Ordering::Relaxed);
    // SAFETY: the kernel passes a valid siginfo; mmap is a system call.
    unsafe {
        let addr = (*info).si_addr() as usize & !(page - 1);
        let mapped = libc::mmap(
            addr as *mut libc::c_void,
            page,
            libc::PROT_READ | libc::PROT_WRITE,
            libc::MAP_PRIVATE | libc::MAP_ANONYMOUS | libc::MAP_FIXED,
            -1,
            0,
        );
        if mapped == libc::MAP_FAILED {
            // Nothing to put there: die of the signal as before.
            libc::signal(libc::SIGBUS, libc::SIG_DFL);
            return;
        }
    }
    FAULTED.store(true, Ordering::Relaxed);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_write_past_a_files_end_is_caught_not_fatal() {
        install();
        // A mapping beyond the end of a file raises SIGBUS on access, as a
        // full tmpfs does.
        let file = tempfile::tempfile().unwrap();
        let page = PAGE.load(Ordering::Relaxed);
        // SAFETY: a fresh shared mapping of a file of size 0.
        unsafe {
            let ptr = libc::mmap(
                std::ptr::null_mut(),
                page,
                libc::PROT_READ | libc::PROT_WRITE,
                libc::MAP_SHARED,
                std::os::fd::AsRawFd::as_raw_fd(&file),
                0,
            );
            assert_ne!(ptr, libc::MAP_FAILED);
            std::ptr::write_volatile(ptr as *mut u8, 7);
            assert!(faulted());
            libc::munmap(ptr, page);
        }
    }
}
