//! What a closest-hit query returns, and which hits count ([`Accept`]), in a module of its own
//! so that the traversals ([`super::traverse`], [`super::packet`], [`super::flat`]) can use them
//! without importing [`super::Accel`], which calls them.

/// A closest hit: the (reordered) triangle index, the world-space distance and barycentrics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    pub prim: u32,
    pub t: f32,
    pub b: [f32; 3],
}

/// Which of the triangle hits a traversal finds count: all of them ([`Every`], the common case,
/// which compiles to the plain block tests: `ALL` is a constant), or those a test keeps
/// ([`Where`]: a cut-out's holes, decided from the triangle and the hit's barycentrics).
pub trait Accept {
    const ALL: bool;
    fn accepts(&self, prim: u32, b: [f32; 3]) -> bool;
}

/// Every hit counts.
pub struct Every;

impl Accept for Every {
    const ALL: bool = true;
    #[inline(always)]
    fn accepts(&self, _: u32, _: [f32; 3]) -> bool {
        true
    }
}

/// The hits for which the closure returns true count.
pub struct Where<F>(pub F);

impl<F: Fn(u32, [f32; 3]) -> bool> Accept for Where<F> {
    const ALL: bool = false;
    #[inline(always)]
    fn accepts(&self, prim: u32, b: [f32; 3]) -> bool {
        (self.0)(prim, b)
    }
}
