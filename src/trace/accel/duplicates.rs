//! Triangles whose (padded) bounding boxes are bitwise identical, grouped before the BVH build.
//!
//! obvhs's PLOC pairs each node with its cheapest neighbour and merges mutual pairs; among
//! identical boxes every candidate costs the same, ties go to the farthest, and only about one
//! pair per run of copies agrees per pass. Thousands of copies of one triangle (collapsed
//! geometry, instances all left at the origin) made the build quadratic: 32k copies took 25 s.
//! Building over one box per group and expanding the groups afterwards keeps it linear.

use std::sync::atomic::{AtomicU8, Ordering};

use obvhs::aabb::Aabb;
use rayon::prelude::*;

/// Groups of triangles with identical boxes, in CSR form: group `g` holds
/// `members[start[g]..start[g + 1]]`, and its box is `boxes[g]`.
pub struct Groups {
    pub boxes: Vec<Aabb>,
    start: Vec<u32>,
    members: Vec<u32>,
}

impl Groups {
    /// The triangles of group `g`.
    pub fn members(&self, g: u32) -> &[u32] {
        &self.members[self.start[g as usize] as usize..self.start[g as usize + 1] as usize]
    }
}

fn bits(b: &Aabb) -> [u32; 6] {
    [
        b.min.x.to_bits(),
        b.min.y.to_bits(),
        b.min.z.to_bits(),
        b.max.x.to_bits(),
        b.max.y.to_bits(),
        b.max.z.to_bits(),
    ]
}

fn hash(b: &Aabb) -> u64 {
    bits(b).iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &w| {
        (h ^ w as u64)
            .wrapping_mul(0x0000_0100_0000_01b3)
            .rotate_left(29)
    })
}

/// Copies of one box from which they are grouped. A few copies are harmless to PLOC (the two
/// halves of every axis-aligned quad share a box) and building over them keeps the better
/// tree: grouping the Cornell box's quad halves cost a fifth of its incoherent rays/s.
const GROUP_FROM_COPIES: usize = 8;

/// Whether some hash bucket holds `GROUP_FROM_COPIES` boxes, as any box with that many copies
/// makes one: a table of saturating counters, about four buckets a box, filled in parallel.
/// Unrelated boxes fill a bucket that far about once in a thousand 1M-triangle scenes (and
/// then the sort below finds no group). It spares nearly every scene the sort of all keys, a
/// tenth of a 1M-triangle build.
fn may_have_copies(boxes: &[Aabb]) -> bool {
    let buckets = (boxes.len() * 4).next_power_of_two();
    let counts: Vec<AtomicU8> = (0..buckets).map(|_| AtomicU8::new(0)).collect();
    let full = GROUP_FROM_COPIES as u8;
    boxes.par_iter().for_each(|b| {
        let c = &counts[hash(b) as usize & (buckets - 1)];
        // Racing threads may both add past `full`, by at most the thread count: no wrap.
        if c.load(Ordering::Relaxed) < full {
            c.fetch_add(1, Ordering::Relaxed);
        }
    });
    counts.par_iter().any(|c| c.load(Ordering::Relaxed) >= full)
}

/// `None` when no box has `GROUP_FROM_COPIES` copies (nearly always, and then nothing is
/// copied); otherwise the groups, copies of one box together, every other triangle alone.
pub fn group_identical(boxes: &[Aabb]) -> Option<Groups> {
    if !may_have_copies(boxes) {
        return None;
    }
    let mut keys: Vec<(u64, u32)> = boxes
        .par_iter()
        .enumerate()
        .map(|(i, b)| (hash(b), i as u32))
        .collect();
    keys.par_sort_unstable();
    let same = |a: &(u64, u32), b: &(u64, u32)| {
        a.0 == b.0 && bits(&boxes[a.1 as usize]) == bits(&boxes[b.1 as usize])
    };
    if !keys
        .windows(GROUP_FROM_COPIES)
        .any(|w| same(&w[0], &w[GROUP_FROM_COPIES - 1]))
    {
        return None;
    }
    // Runs of equal keys of at least `GROUP_FROM_COPIES` are groups, shorter runs stay single
    // triangles (different boxes with one hash split into several runs only when interleaved,
    // which would just leave two groups with the same box).
    let mut group_of = vec![0u32; boxes.len()];
    let mut firsts: Vec<u32> = Vec::new();
    let mut i = 0;
    while i < keys.len() {
        let mut j = i + 1;
        while j < keys.len() && same(&keys[i], &keys[j]) {
            j += 1;
        }
        let run = &keys[i..j];
        let parts: Vec<&[(u64, u32)]> = if run.len() >= GROUP_FROM_COPIES {
            vec![run]
        } else {
            run.chunks(1).collect()
        };
        for part in parts {
            let g = firsts.len() as u32;
            firsts.push(part[0].1);
            for k in part {
                group_of[k.1 as usize] = g;
            }
        }
        i = j;
    }
    let mut count = vec![0u32; firsts.len() + 1];
    for &g in &group_of {
        count[g as usize + 1] += 1;
    }
    for g in 1..count.len() {
        count[g] += count[g - 1];
    }
    let start = count.clone();
    let mut fill = count;
    let mut members = vec![0u32; boxes.len()];
    for (t, &g) in group_of.iter().enumerate() {
        members[fill[g as usize] as usize] = t as u32;
        fill[g as usize] += 1;
    }
    Some(Groups {
        boxes: firsts.iter().map(|&t| boxes[t as usize]).collect(),
        start,
        members,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3A;

    fn b(x: f32) -> Aabb {
        Aabb::new(Vec3A::splat(x), Vec3A::splat(x + 1.0))
    }

    #[test]
    fn distinct_boxes_make_no_groups_and_copies_do() {
        assert!(group_identical(&[b(0.0), b(1.0), b(2.0)]).is_none());
        // A pair of copies is left alone; eight copies of box 0 form one group.
        assert!(group_identical(&[b(0.0), b(1.0), b(0.0), b(1.0)]).is_none());
        let boxes: Vec<Aabb> = [1.0, 2.0, 1.0].into_iter().chain([0.0; 8]).map(b).collect();
        let g = group_identical(&boxes).expect("groups");
        assert_eq!(g.boxes.len(), 4);
        let mut all: Vec<Vec<u32>> = (0..4).map(|i| g.members(i).to_vec()).collect();
        all.sort();
        assert_eq!(
            all,
            vec![vec![0], vec![1], vec![2], vec![3, 4, 5, 6, 7, 8, 9, 10]]
        );
    }

    /// The counting check lets eight copies through and stops seven (with distinct others).
    #[test]
    fn the_bucket_count_passes_exactly_the_scenes_with_enough_copies() {
        let distinct = (0..1000).map(|i| b(i as f32));
        let seven: Vec<Aabb> = distinct.clone().chain([b(0.5); 7]).collect();
        assert!(!may_have_copies(&seven));
        let eight: Vec<Aabb> = distinct.chain([b(0.5); 8]).collect();
        assert!(may_have_copies(&eight));
    }
}
