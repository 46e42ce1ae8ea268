//! Running out of memory is a clean exit: the system allocator, with a failed allocation
//! reported as an error (exit 2) instead of Rust's default, which prints "memory allocation of
//! N bytes failed" and aborts (SIGABRT, a core dump). Stable Rust has no hook for it
//! (`std::alloc::set_alloc_error_hook` is unstable), so the allocator wraps the system's and
//! handles a null pointer itself.
//!
//! With glibc, the process also keeps to one malloc arena ([`one_arena`]).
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
