//! Property tests: random and mutated scene text and random OBJ bytes never panic the loaders.
//! Errors are expected and fine; case counts stay small for 2-core CI.

use std::path::{Path, PathBuf};

use illum::scene::obj::{ObjOptions, parse_obj};
use illum::scene::parse_scene;
use proptest::prelude::*;

fn gallery() -> Vec<(PathBuf, String)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            (p, text)
        })
        .collect()
}

fn scenes_dir() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .display()
        .to_string()
}

/// An error must name the scene file (or a file beside it that the scene refers to).
fn names_the_file<T>(result: Result<T, illum::scene::SceneError>, needle: &str) {
    if let Err(e) = result {
        let message = e.to_string();
        assert!(
            message.contains(needle),
            "the error does not name the file: {message}"
        );
    }
}

/// Replacement values that probe the edges: wrong types, out-of-range and non-finite numbers.
const NASTY: &[&str] = &[
    "0",
    "-1",
    "1",
    "2",
    "3",
    "90.5",
    "180",
    "1e30",
    "-1e-30",
    "nan",
    "inf",
    "-inf",
    "16385",
    "4294967296",
    "\"\"",
    "\"x\"",
    "[]",
    "[0, 0, 0]",
    "[0, 0, 0, 0]",
    "{}",
    "true",
    "[[",
    "]",
    "=",
    "\n",
    "#",
    "\"teapot\"",
    "\"obj\"",
    "[1, 2]",
    "0.0",
    "-0.0",
];

#[derive(Debug, Clone)]
enum Mutation {
    /// Replace the token at this (relative) position with one of [`NASTY`].
    Replace(f64, usize),
    /// Replace the whole value of a `key = value` line (chosen by relative position), which
    /// keeps the text valid TOML more often than byte edits do.
    Value(f64, usize),
    /// Delete a byte range.
    Delete(f64, usize),
    /// Insert text.
    Insert(f64, String),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (0.0..1.0, 0..NASTY.len()).prop_map(|(at, i)| Mutation::Replace(at, i)),
        (0.0..1.0, 0..NASTY.len()).prop_map(|(at, i)| Mutation::Value(at, i)),
        (0.0..1.0, 0..NASTY.len()).prop_map(|(at, i)| Mutation::Value(at, i)),
        (0.0..1.0, 1usize..20).prop_map(|(at, n)| Mutation::Delete(at, n)),
        (0.0..1.0, "[a-z_\\[\\]{}=,.\"0-9\n -]{1,12}").prop_map(|(at, s)| Mutation::Insert(at, s)),
    ]
}

fn char_floor(s: &str, mut i: usize) -> usize {
    i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn apply(text: &str, m: &Mutation) -> String {
    let at = |f: f64| char_floor(text, (f * text.len() as f64) as usize);
    match m {
        Mutation::Replace(f, i) => {
            let start = at(*f);
            let end = text[start..]
                .find([' ', '\n', ',', ']'])
                .map(|n| start + n.max(1))
                .unwrap_or(text.len());
            let end = char_floor(text, end);
            format!("{}{}{}", &text[..start], NASTY[*i], &text[end..])
        }
        Mutation::Value(f, i) => {
            let lines: Vec<&str> = text.lines().collect();
            let keyed: Vec<usize> = (0..lines.len())
                .filter(|&k| lines[k].contains(" = "))
                .collect();
            let Some(&k) = keyed.get((f * keyed.len() as f64) as usize) else {
                return text.to_owned();
            };
            let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
            let key = lines[k].split(" = ").next().unwrap_or_default();
            out[k] = format!("{key} = {}", NASTY[*i]);
            out.join("\n")
        }
        Mutation::Delete(f, n) => {
            let start = at(*f);
            let end = char_floor(text, start + n);
            format!("{}{}", &text[..start], &text[end..])
        }
        Mutation::Insert(f, s) => {
            let start = at(*f);
            format!("{}{}{}", &text[..start], s, &text[start..])
        }
    }
}

fn obj_line() -> impl Strategy<Value = String> {
    let num = prop_oneof![
        Just("0".to_string()),
        Just("nan".to_string()),
        Just("1e39".to_string()),
        (-3.0f32..3.0).prop_map(|x| x.to_string()),
    ];
    let idx = prop_oneof![
        (-6i32..12).prop_map(|i| i.to_string()),
        Just("0".into()),
        Just("a".into())
    ];
    let face_vertex = (
        idx.clone(),
        proptest::option::of(idx.clone()),
        proptest::option::of(idx),
    )
        .prop_map(|(v, t, n)| match (t, n) {
            (None, None) => v,
            (Some(t), None) => format!("{v}/{t}"),
            (None, Some(n)) => format!("{v}//{n}"),
            (Some(t), Some(n)) => format!("{v}/{t}/{n}"),
        });
    prop_oneof![
        proptest::collection::vec(num.clone(), 0..4).prop_map(|v| format!("v {}", v.join(" "))),
        proptest::collection::vec(num.clone(), 0..4).prop_map(|v| format!("vn {}", v.join(" "))),
        proptest::collection::vec(num, 0..3).prop_map(|v| format!("vt {}", v.join(" "))),
        proptest::collection::vec(face_vertex, 0..6).prop_map(|v| format!("f {}", v.join(" "))),
        "[a-z]{0,6}".prop_map(|s| format!("o {s}")),
        "[a-z]{0,6}".prop_map(|s| format!("usemtl {s}")),
        Just("mtllib missing.mtl".to_string()),
        "[ -~]{0,20}",
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn random_text_never_panics(text in "\\PC{0,300}") {
        names_the_file(parse_scene(&text, Path::new("fuzz.toml")), "fuzz.toml");
    }

    #[test]
    fn toml_like_text_never_panics(text in "(\\[\\[?(light|object|camera|render|light_model|materials\\.[a-z]+)\\]\\]?\n|[a-z_]{1,14} = (-?[0-9]{1,4}(\\.[0-9]+)?|nan|inf|\"[a-z-]{0,12}\"|\\[[0-9, .-]{0,20}\\]|\\{ ?kind = \"[a-z]{3,9}\"[a-z0-9 =,_]{0,30} ?\\}|true)\n){0,24}") {
        names_the_file(parse_scene(&text, Path::new("fuzz.toml")), "fuzz.toml");
    }

    #[test]
    fn mutated_gallery_scenes_never_panic(
        which in 0usize..64,
        mutations in proptest::collection::vec(mutation(), 1..6),
    ) {
        let scenes = gallery();
        let (path, text) = &scenes[which % scenes.len()];
        let mut text = text.clone();
        for m in &mutations {
            text = apply(&text, m);
        }
        names_the_file(parse_scene(&text, path), &scenes_dir());
    }

    #[test]
    fn gallery_scenes_with_nasty_values_never_panic(
        which in 0usize..64,
        edits in proptest::collection::vec((0.0..1.0, 0..NASTY.len()), 1..4),
    ) {
        let scenes = gallery();
        let (path, text) = &scenes[which % scenes.len()];
        let mut text = text.clone();
        for (at, i) in edits {
            text = apply(&text, &Mutation::Value(at, i));
        }
        names_the_file(parse_scene(&text, path), &scenes_dir());
    }

    #[test]
    fn random_obj_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        if let Err(e) = parse_obj(&bytes, Path::new("fuzz/x.obj"), ObjOptions::default()) {
            prop_assert!(e.to_string().contains("fuzz/"), "{e}");
        }
    }

    #[test]
    fn obj_like_text_never_panics(lines in proptest::collection::vec(obj_line(), 0..30)) {
        let text = lines.join("\n");
        for options in [ObjOptions::default(), ObjOptions { use_mtl: false, crease_deg: 0.0 }] {
            if let Err(e) = parse_obj(text.as_bytes(), Path::new("fuzz/x.obj"), options) {
                prop_assert!(e.to_string().contains("fuzz/"), "{e}");
            }
        }
    }
}
