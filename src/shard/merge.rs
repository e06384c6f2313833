//! `illum merge`: parts of one render, checked and combined into the one-machine image.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use glam::Mat4;

use super::partial::{Partial, read_partial};
use super::{ShardError, ShardHeader};
use crate::image::Rendered;
use crate::trace::{Span, Sums, rebuild, rendered_from_sums};

/// A merged render.
pub struct Merged {
    pub rendered: Rendered,
    /// What the parts agree on (samples and tile are the whole render's).
    pub header: ShardHeader,
    /// Samples per pixel over the image: min, mean, max.
    pub spp: (u32, f64, u32),
    /// The parts' own times, added up.
    pub seconds: f64,
}

fn name(p: &Path) -> String {
    p.file_name().map_or_else(
        || p.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// Refuses parts of different renders, naming the first field that differs.
fn check_agree(parts: &[(PathBuf, Partial)]) -> Result<(), ShardError> {
    let (first_path, first) = &parts[0];
    let a = &first.header;
    for (path, part) in &parts[1..] {
        let b = &part.header;
        // The size and the scene's settings are part of the scene hash: named first.
        let scene = || {
            Some((
                "scene",
                format!("`{}` (hash {:016x})", b.scene_name, b.scene_hash),
                format!("`{}` (hash {:016x})", a.scene_name, a.scene_hash),
            ))
        };
        let differs: Option<(&str, String, String)> = if b.scene_name != a.scene_name {
            scene()
        } else if b.seed != a.seed {
            Some(("seed", b.seed.to_string(), a.seed.to_string()))
        } else if (b.width, b.height) != (a.width, a.height) {
            Some((
                "size",
                format!("{}x{}", b.width, b.height),
                format!("{}x{}", a.width, a.height),
            ))
        } else if b.spp != a.spp {
            Some(("spp", b.spp.to_string(), a.spp.to_string()))
        } else if b.settings != a.settings {
            Some(("settings", b.settings.clone(), a.settings.clone()))
        } else if b.tile.1 != a.tile.1 {
            Some((
                "tile count",
                format!("/{}", b.tile.1),
                format!("/{}", a.tile.1),
            ))
        } else if b.scene_hash != a.scene_hash {
            scene()
        } else {
            None
        };
        if let Some((field, vb, va)) = differs {
            return Err(ShardError::Mismatch(format!(
                "part {} has {field} {vb}, {} {field} {va}",
                name(path),
                name(first_path)
            )));
        }
    }
    Ok(())
}

/// For each tile, its parts in sample order; refuses overlaps, gaps and missing tiles.
fn check_cover(parts: &[(PathBuf, Partial)]) -> Result<Vec<Vec<usize>>, ShardError> {
    let (tiles, spp) = (parts[0].1.header.tile.1, parts[0].1.header.spp);
    let mut by_tile: BTreeMap<u32, Vec<usize>> = BTreeMap::new();
    for (i, (_, p)) in parts.iter().enumerate() {
        by_tile.entry(p.header.tile.0).or_default().push(i);
    }
    let mut out = Vec::new();
    for t in 0..tiles {
        let where_ = if tiles > 1 {
            format!(" of tile {t}/{tiles}")
        } else {
            String::new()
        };
        let mut list = by_tile
            .remove(&t)
            .ok_or_else(|| ShardError::Coverage(format!("no part holds tile {t}/{tiles}")))?;
        list.sort_by_key(|&i| parts[i].1.header.samples);
        let mut end = 0u32;
        let mut last: Option<usize> = None;
        for &i in &list {
            let (a, b) = parts[i].1.header.samples;
            if a < end {
                let other = name(&parts[last.unwrap_or(i)].0);
                return Err(ShardError::Coverage(format!(
                    "parts {other} and {} overlap at samples {a}..{}{where_}",
                    name(&parts[i].0),
                    end.min(b)
                )));
            }
            if a > end {
                return Err(ShardError::Coverage(format!(
                    "samples {end}..{a}{where_} are in no part"
                )));
            }
            end = b;
            last = Some(i);
        }
        if end < spp {
            return Err(ShardError::Coverage(format!(
                "samples {end}..{spp}{where_} are in no part"
            )));
        }
        out.push(list);
    }
    Ok(out)
}

/// Reads, checks and merges `paths` (in any order). `layers`: convert with the AOV layers (as
/// a render to EXR does).
pub fn merge(paths: &[PathBuf], layers: bool) -> Result<Merged, ShardError> {
    if paths.is_empty() {
        return Err(ShardError::Coverage("no parts given".into()));
    }
    let mut parts = Vec::with_capacity(paths.len());
    for p in paths {
        parts.push((p.clone(), read_partial(p)?));
    }
    check_agree(&parts)?;
    let tiles = check_cover(&parts)?;
    let h = parts[0].1.header.clone();
    let w = h.width as usize;
    let mut sums = vec![Sums::default(); w * h.height as usize];
    for list in &tiles {
        let r0 = parts[list[0]].1.header.rows().0 as usize;
        // Where each stored span is: (part, its piece index).
        let mut index: HashMap<Span, (usize, usize)> = HashMap::new();
        for &i in list {
            for (k, &s) in parts[i].1.spans.iter().enumerate() {
                index.insert(s, (i, k));
            }
        }
        let (rows0, rows1) = parts[list[0]].1.header.rows();
        for k in 0..(rows1 - rows0) as usize * w {
            let get = |span: Span| {
                index.get(&span).map(|&(i, piece)| {
                    let p = &parts[i].1;
                    p.sums[k * p.spans.len() + piece]
                })
            };
            sums[r0 * w + k] = rebuild(h.spp, &get).map_err(|(a, b)| {
                ShardError::Coverage(format!("samples {a}..{b} are in no part"))
            })?;
        }
    }
    let count = |s: &Sums| s.count;
    let spp = (
        sums.iter().map(count).min().unwrap_or(0),
        sums.iter().map(|s| s.count as f64).sum::<f64>() / sums.len().max(1) as f64,
        sums.iter().map(count).max().unwrap_or(0),
    );
    let rendered = rendered_from_sums(
        h.width,
        h.height,
        layers,
        h.alpha_miss,
        Mat4::from_cols_array(&h.view).as_dmat4(),
        &sums,
    )?;
    let seconds = parts.iter().map(|(_, p)| p.header.seconds).sum();
    Ok(Merged {
        rendered,
        header: ShardHeader {
            samples: (0, h.spp),
            tile: (0, 1),
            ..h
        },
        spp,
        seconds,
    })
}
