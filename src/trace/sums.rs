//! Everything additive about a pixel ([`Sums`]) and the canonical order its samples are summed
//! in, so that one machine and a merge of any shards form the same sums bit for bit.
//!
//! **Canonical sum over sample indices `[0, N)`:** split `[0, N)` into its maximal aligned
//! dyadic intervals from the left (N = 100: `[0,64)`, `[64,96)`, `[96,100)`); an aligned
//! dyadic interval `[k·2^j, (k+1)·2^j)` sums as (left half) + (right half), down to single
//! samples; the total is zero + the left fold of the pieces. A sample dropped as non-finite is
//! a zero leaf, so the tree depends on indices only.
//!
//! [`Pieces`] is the binary-counter stack that builds the canonical pieces of a range
//! `[s, e)` as its samples arrive in order. The film folds a pass's pieces into its running
//! value; since pass ends are powers of two and finally N, that running value is always the
//! canonical fold (zero + (a + b) equals (zero + a) + b in IEEE arithmetic: adding +0 only
//! turns −0 into +0).

use glam::Vec3;

use super::integrator::PathSample;
use super::lights::luminance;

/// The additive part of a pixel: radiance sums (f64), squares, luminance squares, counts,
/// hits and the first-hit AOV sums.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Sums {
    pub sum: [f64; 3],
    pub lum_sq: f64,
    pub sum_sq: [f64; 3],
    pub direct: [f64; 3],
    pub albedo: Vec3,
    pub normal: Vec3,
    pub position: Vec3,
    pub depth: f32,
    pub count: u32,
    pub hits: u32,
}

impl Sums {
    /// One sample as a leaf (as if added to zero, exactly).
    pub fn leaf(s: &PathSample) -> Self {
        let r = s.radiance.to_array().map(|v| v as f64);
        let l = luminance(s.radiance) as f64;
        Self {
            sum: r,
            lum_sq: l * l,
            sum_sq: r.map(|v| v * v),
            direct: s.direct.to_array().map(|v| v as f64),
            albedo: s.albedo,
            normal: s.normal,
            position: s.position,
            depth: s.depth,
            count: 1,
            hits: s.hit as u32,
        }
    }

    /// Field-wise `self + other`.
    pub fn combine(&self, o: &Self) -> Self {
        let add3 = |a: [f64; 3], b: [f64; 3]| [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
        Self {
            sum: add3(self.sum, o.sum),
            lum_sq: self.lum_sq + o.lum_sq,
            sum_sq: add3(self.sum_sq, o.sum_sq),
            direct: add3(self.direct, o.direct),
            albedo: self.albedo + o.albedo,
            normal: self.normal + o.normal,
            position: self.position + o.position,
            depth: self.depth + o.depth,
            count: self.count + o.count,
            hits: self.hits + o.hits,
        }
    }
}

/// A half-open range of sample indices `[start, end)`.
pub type Span = (u32, u32);

/// The maximal aligned dyadic intervals of `[a, b)`, from the left.
pub fn canonical_spans(a: u32, b: u32) -> Vec<Span> {
    let mut out = Vec::new();
    let mut s = a as u64;
    let b = b as u64;
    while s < b {
        // The largest power of two dividing `s` (any for 0) that still fits.
        let mut size = if s == 0 {
            1u64 << 32
        } else {
            1u64 << s.trailing_zeros()
        };
        while s + size > b {
            size /= 2;
        }
        out.push((s as u32, (s + size) as u32));
        s += size;
    }
    out
}

/// Most pieces a range of u32 sample indices has (two per bit).
const MAX_PIECES: usize = 64;

/// The binary-counter stack: samples pushed in index order from `start` come out as the
/// canonical pieces of `[start, next)`, siblings merged as (left + right) as soon as both
/// are complete. No allocation: it lives on the worker's stack.
pub struct Pieces {
    sums: [Sums; MAX_PIECES],
    /// Start index and size of each piece.
    spans: [(u32, u32); MAX_PIECES],
    len: usize,
    next: u32,
}

impl Pieces {
    pub fn new(start: u32) -> Self {
        Self {
            sums: [Sums::default(); MAX_PIECES],
            spans: [(0, 0); MAX_PIECES],
            len: 0,
            next: start,
        }
    }

    /// Empties the stack for samples from `start` on, keeping its storage: a worker makes one
    /// `Pieces` (8.7 KB) and restarts it for each pixel, instead of building, zeroing and
    /// moving a fresh one per pixel (which an optimised build did as memset + memcpy, most of
    /// a 1-spp render's time).
    #[inline]
    pub fn restart(&mut self, start: u32) {
        self.len = 0;
        self.next = start;
    }

    /// Appends sample `self.next` (a zero leaf for a dropped sample).
    #[inline]
    pub fn push(&mut self, leaf: Sums) {
        let mut sums = leaf;
        let (mut start, mut size) = (self.next, 1u32);
        self.next += 1;
        while self.len > 0 {
            let (ls, lsize) = self.spans[self.len - 1];
            // Siblings: same size, and the left one starts on a multiple of twice it.
            let aligned = (ls as u64).is_multiple_of(2 * lsize as u64);
            if lsize != size || !aligned {
                break;
            }
            self.len -= 1;
            sums = self.sums[self.len].combine(&sums);
            start = ls;
            size *= 2;
        }
        self.sums[self.len] = sums;
        self.spans[self.len] = (start, size);
        self.len += 1;
    }

    /// The pieces so far, in order, with their spans.
    pub fn pieces(&self) -> impl Iterator<Item = (Span, &Sums)> {
        self.spans[..self.len]
            .iter()
            .zip(&self.sums[..self.len])
            .map(|(&(s, n), sums)| ((s, s + n), sums))
    }

    /// `acc` + the left fold of the pieces.
    #[cfg(test)]
    pub fn fold_into(&self, acc: &Sums) -> Sums {
        self.sums[..self.len].iter().fold(*acc, |a, p| a.combine(p))
    }
}

/// Rebuilds the canonical sum of `[0, n)` from pieces that partition it (each an aligned
/// dyadic interval, as [`canonical_spans`] gives for any sub-range), combining siblings as the
/// tree says: zero + the left fold of the canonical pieces of `[0, n)`. `get(span)` returns a
/// stored piece; `None` where the span is not stored (it is then built from its halves). Errs
/// with the first span that is neither stored nor splittable (a gap).
pub fn rebuild(n: u32, get: &dyn Fn(Span) -> Option<Sums>) -> Result<Sums, Span> {
    fn node(span: Span, get: &dyn Fn(Span) -> Option<Sums>) -> Result<Sums, Span> {
        if let Some(s) = get(span) {
            return Ok(s);
        }
        let size = span.1 - span.0;
        if size < 2 {
            return Err(span);
        }
        let mid = span.0 + size / 2;
        Ok(node((span.0, mid), get)?.combine(&node((mid, span.1), get)?))
    }
    canonical_spans(0, n)
        .into_iter()
        .try_fold(Sums::default(), |acc, span| {
            Ok(acc.combine(&node(span, get)?))
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn canonical_spans_are_maximal_aligned_dyadic_intervals() {
        assert_eq!(canonical_spans(0, 100), [(0, 64), (64, 96), (96, 100)]);
        assert_eq!(
            canonical_spans(50, 100),
            [(50, 52), (52, 56), (56, 64), (64, 96), (96, 100)]
        );
        assert_eq!(canonical_spans(7, 8), [(7, 8)]);
        assert_eq!(canonical_spans(3, 3), []);
        assert_eq!(canonical_spans(0, u32::MAX).len(), 32);
    }

    fn leaf(i: u32) -> Sums {
        // Values whose sums round differently in different orders.
        let v = 1.0 + (i as f64 * 0.7548776662466927).fract() * 1e-3 + (i % 7) as f64 * 1e7;
        Sums {
            sum: [v, v * 3.1, 1.0 / v],
            depth: v as f32,
            count: 1,
            ..Sums::default()
        }
    }

    /// The canonical sum by its definition, straight from the leaves.
    fn reference(n: u32) -> Sums {
        fn tree(a: u32, b: u32) -> Sums {
            if b - a == 1 {
                return leaf(a);
            }
            let m = a + (b - a) / 2;
            tree(a, m).combine(&tree(m, b))
        }
        canonical_spans(0, n)
            .into_iter()
            .fold(Sums::default(), |acc, (a, b)| acc.combine(&tree(a, b)))
    }

    /// The stack over `[s, e)` gives exactly the canonical spans of `[s, e)`, and pieces of
    /// any split of `[0, n)` rebuild the definition's sum bit for bit.
    #[test]
    fn stack_pieces_rebuild_the_canonical_sum() {
        for n in [1u32, 5, 8, 13, 64, 100, 257] {
            let want = reference(n);
            for cuts in [
                vec![],
                vec![n / 2],
                vec![n / 3, n / 2 + 1],
                vec![1, 2, 3, 40],
            ] {
                let mut bounds = vec![0];
                bounds.extend(cuts.into_iter().filter(|&c| c > 0 && c < n));
                bounds.push(n);
                bounds.dedup();
                let mut stored = std::collections::HashMap::new();
                for w in bounds.windows(2) {
                    let mut p = Pieces::new(w[0]);
                    (w[0]..w[1]).for_each(|i| p.push(leaf(i)));
                    let spans: Vec<Span> = p.pieces().map(|(s, _)| s).collect();
                    assert_eq!(spans, canonical_spans(w[0], w[1]));
                    stored.extend(p.pieces().map(|(s, v)| (s, *v)));
                }
                let got = rebuild(n, &|s| stored.get(&s).copied()).unwrap();
                assert_eq!(got, want, "n {n}, bounds {bounds:?}");
            }
        }
    }

    /// Passes ending at 8, 16, 32, …, 2^k and then N fold into the film's running value to the
    /// canonical sum.
    #[test]
    fn power_of_two_passes_fold_to_the_canonical_sum() {
        for n in [3u32, 8, 12, 100, 300] {
            let mut acc = Sums::default();
            let mut done = 0;
            while done < n {
                let end = if done == 0 { 8 } else { done * 2 }.min(n);
                let mut p = Pieces::new(done);
                (done..end).for_each(|i| p.push(leaf(i)));
                acc = p.fold_into(&acc);
                done = end;
            }
            assert_eq!(acc, reference(n), "n {n}");
        }
    }

    /// A `Pieces` restarted after other samples gives what a fresh one gives, bit for bit.
    #[test]
    fn a_restarted_stack_is_a_fresh_one() {
        let mut reused = Pieces::new(0);
        (0..37).for_each(|i| reused.push(leaf(i + 1000)));
        for (start, end) in [(0u32, 5u32), (8, 16), (13, 100)] {
            reused.restart(start);
            let mut fresh = Pieces::new(start);
            for i in start..end {
                reused.push(leaf(i));
                fresh.push(leaf(i));
            }
            let a: Vec<(Span, Sums)> = reused.pieces().map(|(s, v)| (s, *v)).collect();
            let b: Vec<(Span, Sums)> = fresh.pieces().map(|(s, v)| (s, *v)).collect();
            assert_eq!(a, b, "{start}..{end}");
        }
    }

    #[test]
    fn a_missing_piece_is_named() {
        let mut p = Pieces::new(0);
        (0..6).for_each(|i| p.push(leaf(i)));
        let stored: Vec<(Span, Sums)> = p.pieces().map(|(s, v)| (s, *v)).collect();
        let get = |s: Span| stored.iter().find(|(t, _)| *t == s).map(|(_, v)| *v);
        assert_eq!(rebuild(8, &get), Err((6, 7)));
    }
}
