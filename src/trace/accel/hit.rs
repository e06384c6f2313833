//! What a closest-hit query returns, in a module of its own so that the traversals
//! ([`super::traverse`], [`super::packet`], [`super::flat`]) can return it without importing
//! [`super::Accel`], which calls them.

/// A closest hit: the (reordered) triangle index, the world-space distance and barycentrics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    pub prim: u32,
    pub t: f32,
    pub b: [f32; 3],
}
