//! Where in a TOML text an error is: 1-based line and column of a byte offset, and the dotted
//! key path there (`object[2].mesh.stacks`), found from the table headers above it and the key
//! on its line. toml reports a span but not the key in its message when it has a span.

/// 1-based line and column (in characters) of byte `offset` in `text`.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
    (line, before[line_start..].chars().count() + 1)
}

/// The key path of the error at `span`, as the file spells it; empty when none is found.
pub fn key_path(text: &str, span: Option<std::ops::Range<usize>>) -> String {
    let Some(span) = span else {
        return String::new();
    };
    let start = floor_boundary(text, span.start);
    let end = floor_boundary(text, span.end.max(span.start));
    let mut table = String::new();
    let mut array_counts: Vec<(String, usize)> = Vec::new();
    let line_start = text[..start].rfind('\n').map(|i| i + 1).unwrap_or(0);
    for line in text[..line_start].lines() {
        let line = line.trim();
        if let Some(name) = line.strip_prefix("[[").and_then(|l| l.split("]]").next()) {
            let name = name.trim().to_owned();
            let n = match array_counts.iter_mut().find(|(k, _)| *k == name) {
                Some((_, n)) => {
                    *n += 1;
                    *n
                }
                None => {
                    array_counts.push((name.clone(), 0));
                    0
                }
            };
            table = format!("{name}[{n}]");
        } else if let Some(name) = line.strip_prefix('[').and_then(|l| l.split(']').next()) {
            table = name.trim().to_owned();
        }
    }
    let line_end = text[start..]
        .find('\n')
        .map(|i| start + i)
        .unwrap_or(text.len());
    let line = &text[line_start..line_end];
    if let Some(header) = line.trim().strip_prefix('[') {
        // An error in a table header (an unknown table): the header names the key.
        return header.trim_matches(['[', ']']).trim().to_owned();
    }
    let mut parts: Vec<String> = Vec::new();
    if !table.is_empty() {
        parts.push(table);
    }
    if let Some((key, _)) = line.split_once('=')
        && start - line_start > key.len()
    {
        parts.push(key.trim().to_owned());
    }
    let spanned = text[start..end].trim().trim_matches('"');
    let bare = !spanned.is_empty()
        && spanned
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if bare && parts.last().map(String::as_str) != Some(spanned) {
        // The span is a key itself (an unknown field): name it after its table.
        if line[..start - line_start].trim_end().ends_with(['{', ','])
            || line
                .split_once('=')
                .is_some_and(|(k, _)| k.trim() == spanned)
        {
            parts.push(spanned.to_owned());
        }
    }
    parts.join(".")
}

fn floor_boundary(text: &str, mut i: usize) -> usize {
    i = i.min(text.len());
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}
