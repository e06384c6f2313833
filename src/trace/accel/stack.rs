//! The traversal stack shared by the single-ray and the packet traversals.

use std::mem::MaybeUninit;

/// A traversal stack entry: a child reference and the distance at which the ray enters it.
#[derive(Clone, Copy)]
pub struct Entry {
    pub child: u32,
    pub t: f32,
}

/// The traversal stack: a fixed array deep enough for any BVH of realistic depth, spilling to
/// the heap beyond it (so that a degenerate, very deep tree is slow instead of wrong).
pub struct Stack {
    items: [MaybeUninit<Entry>; Stack::FIXED],
    len: usize,
    spill: Vec<Entry>,
}

impl Stack {
    const FIXED: usize = 128;

    #[inline(always)]
    pub fn new() -> Self {
        Self {
            // Uninitialised: clearing 1 KiB per ray would cost as much as a node test.
            items: [MaybeUninit::uninit(); Self::FIXED],
            len: 0,
            spill: Vec::new(),
        }
    }

    #[inline(always)]
    pub fn push(&mut self, e: Entry) {
        if self.len < Self::FIXED {
            self.items[self.len] = MaybeUninit::new(e);
            self.len += 1;
        } else {
            self.spill.push(e);
        }
    }

    /// Pops entries until one is entered within `t_max` (a closer hit culls the others).
    #[inline(always)]
    pub fn pop_within(&mut self, t_max: f32) -> Option<u32> {
        loop {
            let e = self.pop()?;
            if e.t <= t_max {
                return Some(e.child);
            }
        }
    }

    #[inline(always)]
    pub fn pop(&mut self) -> Option<Entry> {
        if let Some(e) = self.spill.pop() {
            return Some(e);
        }
        if self.len == 0 {
            return None;
        }
        self.len -= 1;
        // SAFETY: entries below `len` were written by `push`.
        Some(unsafe { self.items[self.len].assume_init() })
    }
}

/// The children of one node that a ray (or packet) enters, kept sorted far to near.
pub struct Entered {
    order: [Entry; 8],
    len: usize,
}

impl Entered {
    #[inline(always)]
    pub fn new() -> Self {
        Self {
            order: [Entry { child: 0, t: 0.0 }; 8],
            len: 0,
        }
    }

    #[inline(always)]
    pub fn insert(&mut self, e: Entry) {
        let mut j = self.len;
        while j > 0 && self.order[j - 1].t < e.t {
            self.order[j] = self.order[j - 1];
            j -= 1;
        }
        self.order[j] = e;
        self.len += 1;
    }

    /// Pushes all but the nearest child onto `stack`, far ones first so that near ones are
    /// popped first, and returns the nearest (none if no child was entered).
    #[inline(always)]
    pub fn visit_nearest(&self, stack: &mut Stack) -> Option<u32> {
        let (nearest, rest) = self.order[..self.len].split_last()?;
        for e in rest {
            stack.push(*e);
        }
        Some(nearest.child)
    }
}
