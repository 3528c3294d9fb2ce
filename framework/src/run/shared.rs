//! A buffer that the threads of one evaluation write at once, each in parts of its own.
//!
//! Every buffer of an evaluation is laid out per agent (its state block, its buses, its edges),
//! and each agent is evaluated by exactly one thread, so the threads write disjoint parts. What
//! one agent reads of another's (its message, its body) was written in an earlier phase, behind a
//! barrier, or by a sender whose *done* flag the reader acquired. [`Shared`] is how the engine
//! hands out those parts without one `&mut` to the whole buffer; every access is `unsafe` and
//! says why it is sound.

use std::marker::PhantomData;
use std::ops::Range;

/// A mutable buffer shared by the threads of one evaluation.
pub(crate) struct Shared<'a, T> {
    ptr: *mut T,
    len: usize,
    _buffer: PhantomData<&'a mut [T]>,
}

// SAFETY: a `Shared` is only a pointer and a length; the rules of its methods make every use of
// it by several threads free of data races.
unsafe impl<T: Send + Sync> Sync for Shared<'_, T> {}
unsafe impl<T: Send + Sync> Send for Shared<'_, T> {}

impl<T> Clone for Shared<'_, T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for Shared<'_, T> {}

impl<'a, T> Shared<'a, T> {
    /// Shares `buffer` for as long as it is borrowed.
    pub fn new(buffer: &'a mut [T]) -> Self {
        Shared { ptr: buffer.as_mut_ptr(), len: buffer.len(), _buffer: PhantomData }
    }

    /// The number of elements.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Part of the buffer, to write.
    ///
    /// # Safety
    /// While the slice lives, no other thread reads or writes any element of `range`.
    #[inline]
    pub unsafe fn part_mut(&self, range: Range<usize>) -> &'a mut [T] {
        assert!(range.start <= range.end && range.end <= self.len, "{range:?} out of 0..{}", self.len);
        // SAFETY: in bounds (checked above); exclusive by the caller's promise.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(range.start), range.end - range.start) }
    }

    /// Part of the buffer, to read.
    ///
    /// # Safety
    /// While the slice lives, no thread writes any element of `range`.
    #[inline]
    pub unsafe fn part(&self, range: Range<usize>) -> &'a [T] {
        assert!(range.start <= range.end && range.end <= self.len, "{range:?} out of 0..{}", self.len);
        // SAFETY: in bounds (checked above); not written meanwhile by the caller's promise.
        unsafe { std::slice::from_raw_parts(self.ptr.add(range.start), range.end - range.start) }
    }
}

impl<T> Shared<'_, T> {
    /// Hints that `range` is about to be used (a no-op where the processor has no hint).
    #[inline]
    pub fn prefetch(&self, range: Range<usize>) {
        if range.end > self.len || range.is_empty() {
            return;
        }
        #[cfg(target_arch = "x86_64")]
        {
            let line = 64 / std::mem::size_of::<T>().max(1);
            let mut k = range.start;
            while k < range.end {
                // SAFETY: in bounds; a prefetch reads nothing and changes nothing.
                unsafe {
                    std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(self.ptr.add(k) as *const i8);
                }
                k += line.max(1);
            }
        }
    }
}

/// A buffer that threads read while its owners may write other parts of it.
pub(crate) struct SharedRead<'a, T> {
    ptr: *const T,
    len: usize,
    _buffer: PhantomData<&'a [T]>,
}

// SAFETY: as for `Shared`; reads only.
unsafe impl<T: Send + Sync> Sync for SharedRead<'_, T> {}
unsafe impl<T: Send + Sync> Send for SharedRead<'_, T> {}

impl<T> Clone for SharedRead<'_, T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for SharedRead<'_, T> {}

impl<'a, T> SharedRead<'a, T> {
    /// A buffer nobody writes.
    pub fn new(buffer: &'a [T]) -> Self {
        SharedRead { ptr: buffer.as_ptr(), len: buffer.len(), _buffer: PhantomData }
    }

    /// Part of the buffer, to read.
    ///
    /// # Safety
    /// While the slice lives, no thread writes any element of `range`.
    #[inline]
    pub unsafe fn part(&self, range: Range<usize>) -> &'a [T] {
        assert!(range.start <= range.end && range.end <= self.len, "{range:?} out of 0..{}", self.len);
        // SAFETY: in bounds (checked above); not written meanwhile by the caller's promise.
        unsafe { std::slice::from_raw_parts(self.ptr.add(range.start), range.end - range.start) }
    }
}

impl<'a, T> Shared<'a, T> {
    /// The same buffer, for reading.
    pub fn reader(&self) -> SharedRead<'a, T> {
        SharedRead { ptr: self.ptr, len: self.len, _buffer: PhantomData }
    }
}
