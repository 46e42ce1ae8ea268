//! Running out of memory is a clean exit: the system allocator, with a failed allocation
//! reported as an error (exit 2) instead of Rust's default, which prints "memory allocation of
//! N bytes failed" and aborts (SIGABRT, a core dump). Stable Rust has no hook for it
//! (`std::alloc::set_alloc_error_hook` is unstable), so the allocator wraps the system's and
//! handles a null pointer itself.
//!
//! With glibc, the process also keeps to one malloc arena ([`one_arena`]), and a mapped input
//! cut short while it is read ends the process cleanly too ([`bus_error_is_bad_input`]).
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::io::Write;

struct ExitOnFailure;

// SAFETY: every call is forwarded to `System` unchanged; only a null result is acted on, by
// ending the process, so no caller sees a pointer `System` did not give.
unsafe impl GlobalAlloc for ExitOnFailure {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract is `System`'s.
        checked(unsafe { System.alloc(layout) }, layout)
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as for `alloc`.
        checked(unsafe { System.alloc_zeroed(layout) }, layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as for `alloc`.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: as for `alloc`; the layout of the failed request is the new size's.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        checked(
            p,
            Layout::from_size_align(new_size, layout.align()).unwrap_or(layout),
        )
    }
}

#[global_allocator]
static ALLOCATOR: ExitOnFailure = ExitOnFailure;

/// `p`, or the process ended with a message when it is null. The message is formatted
/// straight to the unbuffered stderr, which allocates nothing.
fn checked(p: *mut u8, layout: Layout) -> *mut u8 {
    if p.is_null() {
        let _ = writeln!(
            std::io::stderr(),
            "gaitcal: error: out of memory: an allocation of {} bytes failed (a memory limit \
             such as ulimit -v, or a machine short of memory); a recording too long for memory \
             can be read in chunks (gaitcal strides, gaitcal fit --stream)",
            layout.size()
        );
        std::process::exit(2);
    }
    p
}

/// Keeps glibc's allocator to one arena. By default each thread that allocates gets an arena of
/// its own, and a block freed in one is not reused by another: a recording read in chunks,
/// whose chunks are parsed on one thread while the last is worked on by another, left some
/// 40 MB of such free blocks on a week of samples (docs/performance.md). The pipeline allocates
/// large blocks, rarely, so one arena costs it no time.
pub fn one_arena() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets a parameter of the allocator, before any thread is started; a
    // value it refuses leaves the default.
    unsafe {
        libc::mallopt(libc::M_ARENA_MAX, 1);
    }
}

/// A large CSV recording is mapped, not read (`gaitcal::io::read_input_mapped`): another
/// program that truncates it while it is read makes the first byte past its new end raise
/// SIGBUS, which by default kills the process with a core dump. With this handler the process
/// ends as for other bad input instead: a message, and exit code 2.
pub fn bus_error_is_bad_input() {
    #[cfg(unix)]
    // SAFETY: the action is zeroed and then given a handler and an empty mask, as sigaction
    // expects; the handler only calls async-signal-safe functions (write, _exit).
    unsafe {
        let mut action: libc::sigaction = std::mem::zeroed();
        action.sa_sigaction = on_bus_error as extern "C" fn(libc::c_int) as libc::sighandler_t;
        libc::sigemptyset(&mut action.sa_mask);
        libc::sigaction(libc::SIGBUS, &action, std::ptr::null_mut());
    }
}

/// Ends the process with a message and exit code 2 (async-signal-safe: no allocation, no
/// lock).
#[cfg(unix)]
extern "C" fn on_bus_error(_signal: libc::c_int) {
    const MESSAGE: &[u8] = b"gaitcal: error: an input file was cut short while it was read \
        (SIGBUS): was it being rewritten? Run again once it is complete, or on a copy\n";
    // SAFETY: write and _exit are async-signal-safe; MESSAGE is a static buffer.
    unsafe {
        libc::write(2, MESSAGE.as_ptr().cast(), MESSAGE.len());
        libc::_exit(2);
    }
}
