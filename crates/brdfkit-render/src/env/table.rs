//! The memory of the environment's random-access tables: an anonymous memory map (memmap2),
//! zero-filled by the kernel and, on Linux, advised into transparent huge pages (where the
//! kernel allows it: `madvise` mode), which spares the misses of the translation buffer in the
//! lookups of a render and most of the page faults of filling the tables.

use memmap2::MmapMut;

/// Types whose all-zero bit pattern is a valid value and that need no more alignment than a
/// page gives.
pub(crate) trait Zeroable: Copy {}
impl Zeroable for [f32; 4] {}
impl Zeroable for u32 {}

/// A fixed-size table of `T`, zeroed, in its own memory map.
pub(crate) struct Table<T: Zeroable> {
    map: MmapMut,
    len: usize,
    _t: std::marker::PhantomData<T>,
}

impl<T: Zeroable> Table<T> {
    /// `len` zeroed values.
    pub(crate) fn zeroed(len: usize) -> Table<T> {
        let bytes = std::mem::size_of::<T>().checked_mul(len.max(1)).expect("table size");
        let map = MmapMut::map_anon(bytes).unwrap_or_else(|_| {
            std::alloc::handle_alloc_error(std::alloc::Layout::from_size_align(bytes, 4096).expect("table size"))
        });
        // Only how the pages are backed changes, never their contents: a refusal is harmless.
        #[cfg(target_os = "linux")]
        let _ = map.advise(memmap2::Advice::HugePage);
        debug_assert!((map.as_ptr() as usize).is_multiple_of(std::mem::align_of::<T>()));
        Table { map, len, _t: std::marker::PhantomData }
    }
}

impl<T: Zeroable> std::ops::Deref for Table<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        // SAFETY: the map is page-aligned, holds at least `len` values of `T` and every bit
        // pattern it can hold (zeroes, or values written through `deref_mut`) is a `T`.
        unsafe { std::slice::from_raw_parts(self.map.as_ptr() as *const T, self.len) }
    }
}

impl<T: Zeroable> std::ops::DerefMut for Table<T> {
    fn deref_mut(&mut self) -> &mut [T] {
        // SAFETY: as in `deref`, borrowed mutably through `self`.
        unsafe { std::slice::from_raw_parts_mut(self.map.as_mut_ptr() as *mut T, self.len) }
    }
}

impl<T: Zeroable> Clone for Table<T> {
    fn clone(&self) -> Table<T> {
        let mut t = Table::zeroed(self.len);
        t.copy_from_slice(self);
        t
    }
}

impl<T: Zeroable + PartialEq> PartialEq for Table<T> {
    fn eq(&self, o: &Table<T>) -> bool {
        **self == **o
    }
}

impl<T: Zeroable> std::fmt::Debug for Table<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Table({} entries)", self.len)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_are_zeroed_writable_and_cloned() {
        let mut t: Table<[f32; 4]> = Table::zeroed(100_000);
        assert_eq!(t.len(), 100_000);
        assert!(t.iter().all(|v| *v == [0.0; 4]));
        t[99_999] = [1.0, 2.0, 3.0, 4.0];
        let c = t.clone();
        assert_eq!(c[99_999], [1.0, 2.0, 3.0, 4.0]);
        assert!(c == t);
        let e: Table<u32> = Table::zeroed(0);
        assert!(e.is_empty());
    }
}
