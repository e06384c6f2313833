//! What every manifest of independent tasks shares: `illum check --manifest`'s suites of
//! `[[test]]`s and `illum render --manifest`'s `[[job]]`s. One TOML file of tables of one
//! kind, read into the caller's spec type with errors that name the file and the field
//! (`job[3].scene`); paths relative to the manifest's folder; and round-robin shards for
//! `--shard I/N`, so that the shards of one manifest cover every entry exactly once and stay
//! balanced as entries are added anywhere (`docs/distributed.md`).

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;

/// The largest image side an entry may ask for, as for `illum render`.
pub const MAX_SIDE: u32 = 16384;

#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// TOML syntax, as toml reports it (with line and column).
    #[error("{}: {message}", path.display())]
    Parse { path: PathBuf, message: String },
    /// A key of the wrong type, unknown or invalid: `field` is `test[1].mode`, say.
    #[error("{}: `{field}`: {message}", path.display())]
    Invalid {
        path: PathBuf,
        field: String,
        message: String,
    },
}

/// The error for `field` of the manifest at `path`.
pub fn invalid(path: &Path, field: impl Into<String>, message: impl Into<String>) -> ManifestError {
    ManifestError::Invalid {
        path: path.to_path_buf(),
        field: field.into(),
        message: message.into(),
    }
}

/// Reads the manifest at `path` (see [`parse_tables`]).
pub fn read_tables<T: DeserializeOwned>(path: &Path, key: &str) -> Result<Vec<T>, ManifestError> {
    let text = std::fs::read_to_string(path).map_err(|source| ManifestError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_tables(&text, path, key)
}

/// The `[[key]]` tables of manifest text, each deserialized on its own so that an unknown key
/// or a wrong type names its table (`test[1]: unknown field ...`). A manifest holds those
/// tables and nothing else, and at least one.
pub fn parse_tables<T: DeserializeOwned>(
    text: &str,
    path: &Path,
    key: &str,
) -> Result<Vec<T>, ManifestError> {
    let mut table: toml::Table =
        text.parse()
            .map_err(|e: toml::de::Error| ManifestError::Parse {
                path: path.to_path_buf(),
                message: e.to_string().trim_end().to_owned(),
            })?;
    if let Some(other) = table.keys().find(|k| *k != key) {
        return Err(invalid(
            path,
            other.clone(),
            format!("unknown key: a manifest holds [[{key}]] tables only"),
        ));
    }
    let entries = match table.remove(key) {
        None => Vec::new(),
        Some(toml::Value::Array(entries)) => entries,
        Some(_) => {
            return Err(invalid(path, key, format!("must be [[{key}]] tables")));
        }
    };
    if entries.is_empty() {
        return Err(invalid(
            path,
            key,
            format!("no [[{key}]] tables: the manifest is empty"),
        ));
    }
    entries
        .into_iter()
        .enumerate()
        .map(|(i, entry)| {
            entry.try_into::<T>().map_err(|e| {
                invalid(
                    path,
                    format!("{key}[{i}]"),
                    e.to_string().trim_end().to_owned(),
                )
            })
        })
        .collect()
}

/// The entries of shard `index` of `count` (`--shard I/N`), with their indices: entry `i`
/// (0-based, in file order) goes to shard `i mod count`.
pub fn shard<T>(entries: &[T], index: u32, count: u32) -> impl Iterator<Item = (usize, &T)> {
    entries
        .iter()
        .enumerate()
        .filter(move |(i, _)| *i as u64 % u64::from(count) == u64::from(index))
}

/// The folder that the manifest's relative paths start from.
pub fn folder(path: &Path) -> &Path {
    path.parent().unwrap_or(Path::new(""))
}

/// `width` and `height` of entry `entry`, each in `1..=MAX_SIDE` where given.
pub fn check_sides(
    path: &Path,
    entry: &str,
    width: Option<u32>,
    height: Option<u32>,
) -> Result<(), ManifestError> {
    for (key, side) in [("width", width), ("height", height)] {
        if let Some(s) = side.filter(|&s| s == 0 || s > MAX_SIDE) {
            return Err(invalid(
                path,
                format!("{entry}.{key}"),
                format!("{s} is outside 1..={MAX_SIDE}"),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Entry {
        #[allow(dead_code)]
        a: u32,
    }

    #[test]
    fn the_shards_hold_every_entry_once() {
        for n in [1usize, 2, 5, 7] {
            let entries: Vec<usize> = (0..n).collect();
            for count in 1..=4u32 {
                let mut seen: Vec<usize> = (0..count)
                    .flat_map(|index| shard(&entries, index, count).map(|(i, _)| i))
                    .collect();
                seen.sort_unstable();
                assert_eq!(seen, entries, "{n} entries, {count} shards");
            }
        }
    }

    #[test]
    fn errors_name_the_table_and_the_key() {
        let parse = |text: &str| {
            parse_tables::<Entry>(text, Path::new("m.toml"), "job")
                .unwrap_err()
                .to_string()
        };
        let e = parse("[[job]]\na = 1\n[[job]]\na = \"x\"\n");
        assert!(e.starts_with("m.toml: `job[1]`"), "{e}");
        let e = parse("[[job]]\na = 1\nb = 2\n");
        assert!(e.contains("`job[0]`") && e.contains('b'), "{e}");
        let e = parse("[[test]]\na = 1\n");
        assert!(e.contains("`test`") && e.contains("[[job]]"), "{e}");
        assert!(parse("").contains("empty"));
        assert!(parse("[[job]\n").starts_with("m.toml: "));
    }
}
