//! The memory of large fresh batch outputs (Linux): mapped by the bindings, with at most two spares.
//!
//! numpy asks huge pages for an array of 4 MB or more, and one above glibc's largest mmap
//! threshold (32 MB; 10 000 Talos mass matrices: 115 MB) is mapped fresh by `malloc` and
//! unmapped by `free`: every batch paid the kernel's zeroing of every page on first touch
//! (measured: 2.0–2.9 µs of system time per Talos state, more than the CRBA), and under
//! `defrag=madvise` stalls in compaction (10 ms in a 4.3 MB batch, up to 0.3 s). Here the output is a
//! numpy array over an anonymous mapping of ours (2 MB aligned, `MADV_HUGEPAGE` as numpy asks),
//! whose base object gives the mapping back when the array is freed:
//!
//! * at most [`SPARES`] mappings of at most [`SPARE_MAX_BYTES`] each are kept, the most
//!   recently freed; any other is unmapped at once (the bound on what is retained);
//! * a kept mapping is `MADV_FREE`d: its pages go back to the kernel whenever memory is
//!   needed (without swapping; shown as `LazyFree` in `/proc/self/smaps`), and while the
//!   kernel has not taken them a new output over the mapping writes them without page faults;
//! * a spare serves an output of `len` bytes only when it is at most twice `len` (rounded to
//!   2 MB), so an array never holds more than twice its size.
//!
//! The array is an ordinary C-contiguous writeable float64 ndarray; what differs from numpy's
//! own: it does not own its data (`flags.owndata` is False, `base` is the mapping's capsule; so
//! `ndarray.resize` refuses it, as for any view), and tracemalloc does not see it.

use pyo3::prelude::*;

/// The smallest fresh batch output (bytes) that is mapped here: numpy's threshold for asking for
/// huge pages (smaller ones are numpy's, which glibc's heap serves from memory it keeps).
pub const BIG_BYTES: usize = 4 << 20;
/// How many freed mappings are kept for reuse.
const SPARES: usize = 2;
/// The largest mapping kept for reuse (larger ones are unmapped when their array is freed):
/// with [`SPARES`], at most 512 MB kept, all of it the kernel's to take back (`MADV_FREE`).
const SPARE_MAX_BYTES: usize = 256 << 20;
/// Transparent huge page size (x86-64, aarch64 with 4 KB pages): mappings are aligned to it.
const HUGE: usize = 2 << 20;

/// An anonymous private mapping of `len` bytes (a multiple of [`HUGE`]) at `ptr`.
pub struct Mapping {
    ptr: *mut u8,
    len: usize,
}
// SAFETY: a mapping is memory of the process, usable from any thread; one owner at a time.
unsafe impl Send for Mapping {}

impl Mapping {
    pub fn ptr(&self) -> *mut f64 {
        self.ptr.cast()
    }
}

impl Drop for Mapping {
    fn drop(&mut self) {
        #[cfg(target_os = "linux")]
        // SAFETY: the mapping is ours and nothing refers to it any more
        unsafe {
            sys::munmap(self.ptr.cast(), self.len)
        };
    }
}

#[cfg(target_os = "linux")]
mod sys {
    use std::ffi::{c_int, c_void};
    unsafe extern "C" {
        pub fn mmap(addr: *mut c_void, len: usize, prot: c_int, flags: c_int, fd: c_int, off: i64) -> *mut c_void;
        pub fn munmap(addr: *mut c_void, len: usize) -> c_int;
        pub fn madvise(addr: *mut c_void, len: usize, advice: c_int) -> c_int;
    }
    pub const PROT_READ_WRITE: c_int = 0x1 | 0x2;
    pub const MAP_PRIVATE_ANONYMOUS: c_int = 0x02 | 0x20;
    pub const MADV_FREE: c_int = 8;
    pub const MADV_HUGEPAGE: c_int = 14;
}

/// A fresh mapping of at least `bytes` (rounded up to [`HUGE`], aligned to it), None when the
/// kernel refuses (no address space).
#[cfg(target_os = "linux")]
fn map(bytes: usize) -> Option<Mapping> {
    let len = bytes.checked_next_multiple_of(HUGE)?.max(HUGE);
    let total = len.checked_add(HUGE)?;
    // SAFETY: a new anonymous mapping; its unaligned ends are unmapped, the rest is ours
    unsafe {
        let p = sys::mmap(std::ptr::null_mut(), total, sys::PROT_READ_WRITE, sys::MAP_PRIVATE_ANONYMOUS, -1, 0);
        if p as isize == -1 {
            return None;
        }
        let p = p.cast::<u8>();
        let head = p.align_offset(HUGE);
        if head > 0 {
            sys::munmap(p.cast(), head);
        }
        let tail = HUGE - head;
        if tail > 0 {
            sys::munmap(p.add(head + len).cast(), tail);
        }
        let ptr = p.add(head);
        sys::madvise(ptr.cast(), len, sys::MADV_HUGEPAGE); // (a hint: an error changes nothing)
        Some(Mapping { ptr, len })
    }
}

/// The freed mappings kept for reuse (the most recent last). A lock, not the GIL's cell: the
/// arrays' destructors may run where no Python token can be had (interpreter shutdown). It is
/// only taken by threads that hold the GIL (a call, an array's deallocation), so a `fork` (which
/// holds the GIL) never copies it locked.
static SPARE: std::sync::Mutex<arrayvec::ArrayVec<Mapping, SPARES>> = std::sync::Mutex::new(arrayvec::ArrayVec::new_const());

fn spares() -> std::sync::MutexGuard<'static, arrayvec::ArrayVec<Mapping, SPARES>> {
    SPARE.lock().unwrap_or_else(|e| e.into_inner())
}

/// A mapping for an output of `bytes` (≥ [`BIG_BYTES`]): a spare one when one fits (the bool is
/// true: its pages may be resident, written without faults), else a fresh one; None when the
/// kernel refuses a mapping (not on Linux: always None, numpy's memory is used).
pub fn take(bytes: usize) -> Option<(Mapping, bool)> {
    #[cfg(target_os = "linux")]
    {
        let len = bytes.checked_next_multiple_of(HUGE)?;
        let spare = {
            let mut s = spares();
            s.iter().rposition(|m| m.len >= len && m.len / 2 <= len).map(|k| s.remove(k))
        };
        match spare {
            Some(m) => Some((m, true)),
            None => map(len).map(|m| (m, false)),
        }
    }
    #[cfg(not(target_os = "linux"))]
    {
        let _ = bytes;
        None
    }
}

/// Gives back the mapping of a freed output: kept (`MADV_FREE`d) when small enough, the oldest
/// spare unmapped when there are already [`SPARES`]; unmapped otherwise.
pub fn give_back(m: Mapping) {
    #[cfg(target_os = "linux")]
    {
        if m.len > SPARE_MAX_BYTES {
            return drop(m); // (unmapped)
        }
        // SAFETY: the mapping is ours; its contents are not needed any more
        unsafe { sys::madvise(m.ptr.cast(), m.len, sys::MADV_FREE) };
        let old = {
            let mut s = spares();
            let old = if s.is_full() { Some(s.remove(0)) } else { None };
            s.push(m);
            old
        };
        drop(old); // (unmapped, outside the lock)
    }
    #[cfg(not(target_os = "linux"))]
    drop(m);
}

/// The bytes of the spare mappings (for the tests of the bound).
#[pyfunction]
pub fn _spare_output_bytes() -> usize {
    spares().iter().map(|m| m.len).sum()
}
