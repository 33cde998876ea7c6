//! A counting global allocator for the fuzz programs: live bytes, a per-input peak, and a
//! hard cap. An input that makes the parser ask for more than the cap (a header claiming
//! 10^12 frames, say) is written to the armed dump file before the process aborts, so the
//! finding survives the abort. Install it with
//! `#[global_allocator] static A: onbeat_fuzz::alloc::CappedAlloc = onbeat_fuzz::alloc::CappedAlloc;`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::fs::File;
use std::io::Write;
use std::sync::atomic::{AtomicBool, AtomicPtr, AtomicUsize, Ordering};
use std::sync::{Mutex, OnceLock};

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);
static INSTALLED: AtomicBool = AtomicBool::new(false);
/// Hard cap on live bytes (default 2 GiB).
static CAP: AtomicUsize = AtomicUsize::new(2 << 30);
static CURRENT: AtomicPtr<u8> = AtomicPtr::new(std::ptr::null_mut());
static CURRENT_LEN: AtomicUsize = AtomicUsize::new(0);
static DUMP: OnceLock<Mutex<Option<File>>> = OnceLock::new();

/// The counting allocator (a thin layer over the system allocator).
pub struct CappedAlloc;

// SAFETY: every call is forwarded to `System` unchanged; the counters are atomics and
// the over-cap path writes with a pre-opened file (no allocation) and aborts.
unsafe impl GlobalAlloc for CappedAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        account(layout.size());
        // SAFETY: forwarded.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        account(layout.size());
        // SAFETY: forwarded.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        // SAFETY: forwarded.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if new_size > layout.size() {
            account(new_size - layout.size());
        } else {
            LIVE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
        }
        // SAFETY: forwarded.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

fn account(size: usize) {
    INSTALLED.store(true, Ordering::Relaxed);
    let live = LIVE.fetch_add(size, Ordering::Relaxed).saturating_add(size);
    PEAK.fetch_max(live, Ordering::Relaxed);
    if live > CAP.load(Ordering::Relaxed) {
        over_cap(size);
    }
}

#[cold]
fn over_cap(size: usize) -> ! {
    let _ = std::io::stderr().write_all(
        b"onbeat-fuzz: an input made the parser allocate past the cap; input written to the dump file\n",
    );
    let _ = size;
    if CURRENT.load(Ordering::SeqCst).is_null() {
        let _ = std::io::stderr()
            .write_all(b"onbeat-fuzz: (no input was running: the harness itself allocated it)\n");
    }
    dump_current();
    std::process::abort();
}

/// Writes the input being run to the armed dump file (if any). Allocation-free.
pub fn dump_current() {
    let ptr = CURRENT.load(Ordering::SeqCst);
    let len = CURRENT_LEN.load(Ordering::SeqCst);
    if let Some(lock) = DUMP.get() {
        if let Ok(mut guard) = lock.try_lock() {
            if let Some(file) = guard.as_mut() {
                if !ptr.is_null() {
                    // SAFETY: the runner publishes the input it is running and keeps it
                    // alive until it clears the pointer.
                    let data = unsafe { std::slice::from_raw_parts(ptr, len) };
                    let _ = file.write_all(data);
                    let _ = file.flush();
                }
            }
        }
    }
}

/// Opens the file an over-cap or hanging input is written to.
pub fn arm(file: File) {
    let lock = DUMP.get_or_init(|| Mutex::new(None));
    if let Ok(mut guard) = lock.lock() {
        *guard = Some(file);
    }
}

/// Publishes the input being run (null: none).
pub fn set_current(input: &[u8]) {
    CURRENT_LEN.store(input.len(), Ordering::SeqCst);
    CURRENT.store(input.as_ptr() as *mut u8, Ordering::SeqCst);
}

/// Clears the published input.
pub fn clear_current() {
    CURRENT.store(std::ptr::null_mut(), Ordering::SeqCst);
}

/// Whether the counting allocator is the global one (else the figures are zero).
pub fn installed() -> bool {
    INSTALLED.load(Ordering::Relaxed)
}

/// Live bytes now.
pub fn live() -> usize {
    LIVE.load(Ordering::Relaxed)
}

/// Starts a new peak measurement at the current live bytes.
pub fn reset_peak() -> usize {
    let live = LIVE.load(Ordering::Relaxed);
    PEAK.store(live, Ordering::Relaxed);
    live
}

/// Highest live bytes since [`reset_peak`].
pub fn peak() -> usize {
    PEAK.load(Ordering::Relaxed)
}

/// Sets the hard cap on live bytes.
pub fn set_cap(bytes: usize) {
    CAP.store(bytes, Ordering::Relaxed);
}
