//! Draws from per-cluster decisions: consecutive clusters drawn alike (the same lights, see
//! `cluster_lights`) share one draw, clusters left out entirely (see `culled_clusters`) get
//! none, and an object never takes more than [`MAX_DRAWS`] draws.

use super::cluster_lights::{CLUSTER_TRIANGLES, LightDraw};

/// Draws an object is split into at most: beyond this, neighbouring clusters are merged
/// (their lights united, drawn when either is) until the draws fit. On lavapipe 940 draws
/// cost no more than 341 (`phong_lights_missing_pixels`, 100k triangles), and a cap of 512,
/// which merged that sphere's 1° spots into pairs of clusters, left them 2.5x the cost they
/// have at this one.
pub const MAX_DRAWS: usize = 4096;

/// One draw's clusters: `start..end` in units of `size` triangles, drawn as `set` says.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Span<T> {
    pub start: usize,
    pub end: usize,
    pub set: T,
}

impl<T> Span<T> {
    /// The span as a range of an index list of `index_count` indices (clusters of `size`
    /// triangles), drawn with the lights `first_light..first_light + light_count`.
    pub fn draw(
        &self,
        size: usize,
        index_count: u32,
        (first_light, light_count): (u32, u32),
    ) -> LightDraw {
        let first_index = (self.start * size * 3).min(index_count as usize) as u32;
        let end_index = (self.end * size * 3).min(index_count as usize) as u32;
        LightDraw {
            first_index,
            index_count: end_index - first_index,
            first_light,
            light_count,
        }
    }
}

/// The spans of `sets` (one per cluster of [`CLUSTER_TRIANGLES`]; `None`: not drawn) and
/// the cluster size they are in: runs of equal sets, after merging neighbouring pairs with
/// `unite` until at most [`MAX_DRAWS`] remain. A merged pair is drawn when either was.
pub fn spans<T: Clone + PartialEq>(
    mut sets: Vec<Option<T>>,
    unite: impl Fn(&T, &T) -> T,
) -> (Vec<Span<T>>, usize) {
    let mut size = CLUSTER_TRIANGLES;
    loop {
        let runs = runs_of(&sets);
        if runs.len() <= MAX_DRAWS {
            let spans = runs
                .into_iter()
                .filter_map(|(start, end)| {
                    let set = sets[start].clone()?;
                    Some(Span { start, end, set })
                })
                .collect();
            return (spans, size);
        }
        sets = sets
            .chunks(2)
            .map(|pair| match (&pair[0], pair.get(1).unwrap_or(&None)) {
                (Some(a), Some(b)) => Some(unite(a, b)),
                (Some(a), None) | (None, Some(a)) => Some(a.clone()),
                (None, None) => None,
            })
            .collect();
        size *= 2;
    }
}

/// Runs `(start, end)` of consecutive equal sets, drawn ones or not.
fn runs_of<T: PartialEq>(sets: &[Option<T>]) -> Vec<(usize, usize)> {
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for (i, set) in sets.iter().enumerate() {
        match runs.last_mut() {
            Some((start, end)) if sets[*start] == *set => *end = i + 1,
            _ => runs.push((i, i + 1)),
        }
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_neighbours_share_a_span_and_left_out_ones_get_none() {
        let sets = [Some(1), Some(1), Some(2), None, None, Some(2), Some(1)].to_vec();
        let (spans, size) = spans(sets, |a, b| a | b);
        assert_eq!(size, CLUSTER_TRIANGLES);
        let got: Vec<_> = spans.iter().map(|s| (s.start, s.end, s.set)).collect();
        assert_eq!(got, [(0, 2, 1), (2, 3, 2), (5, 6, 2), (6, 7, 1)]);
    }

    #[test]
    fn too_many_spans_merge_pairs_drawn_when_either_is() {
        // Every other cluster left out: 2 * MAX_DRAWS + 2 alternating runs.
        let sets: Vec<Option<()>> = (0..2 * MAX_DRAWS + 2)
            .map(|i| (i % 2 == 0).then_some(()))
            .collect();
        let (spans, size) = spans(sets, |_, _| ());
        assert_eq!(size, 2 * CLUSTER_TRIANGLES);
        assert_eq!(spans.len(), 1);
        assert_eq!((spans[0].start, spans[0].end), (0, MAX_DRAWS + 1));
    }

    #[test]
    fn a_span_ends_at_the_index_count() {
        let span = Span {
            start: 1,
            end: 3,
            set: (),
        };
        let d = span.draw(
            CLUSTER_TRIANGLES,
            (CLUSTER_TRIANGLES * 3 * 2 + 30) as u32,
            (7, 2),
        );
        let first = CLUSTER_TRIANGLES as u32 * 3;
        assert_eq!((d.first_index, d.index_count), (first, first + 30));
        assert_eq!((d.first_light, d.light_count), (7, 2));
    }
}
