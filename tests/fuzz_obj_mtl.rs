//! Property tests for the OBJ and MTL loaders: random MTL statements, token-mutated copies of
//! the Cornell box's OBJ and MTL written to disk and loaded as a scene (OBJ alone and through a
//! TOML scene). No input may panic, and every error must name a file: the OBJ, its MTL or the
//! TOML scene. Case counts are modest for 2-core CI; PROPTEST_CASES raises them.

use std::path::Path;

use illum::scene::load_scene;
use illum::scene::obj::parse_mtl;
use proptest::prelude::*;

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(64)
}

fn data(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/cbox-area")
        .join(name);
    std::fs::read_to_string(path).unwrap()
}

const KEYWORDS: &[&str] = &[
    "newmtl",
    "Ka",
    "Kd",
    "Ks",
    "Ke",
    "Tf",
    "Ns",
    "Ni",
    "d",
    "Tr",
    "illum",
    "map_Kd",
    "bump",
    "Pr",
    "sharpness",
    "#",
    "Kx",
    "",
];

const VALUES: &[&str] = &[
    "0", "1", "-1", "0.5", "1e39", "-1e-39", "nan", "inf", "-halo", "xyz", "spectral", "a.png",
    "x", "", "1,0", "1/2", "\u{fffd}", "0x1",
];

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        (0..VALUES.len()).prop_map(|i| VALUES[i].to_string()),
        any::<f32>().prop_map(|x| x.to_string()),
        "[ -~]{0,8}",
    ]
}

fn mtl_line() -> impl Strategy<Value = String> {
    (0..KEYWORDS.len(), proptest::collection::vec(value(), 0..5))
        .prop_map(|(k, v)| format!("{} {}", KEYWORDS[k], v.join(" ")))
}

/// A token-level edit of a text: replace, delete or duplicate the token at a relative position.
#[derive(Debug, Clone)]
enum Edit {
    Replace(prop::sample::Index, String),
    Delete(prop::sample::Index),
    DuplicateLine(prop::sample::Index),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<prop::sample::Index>(), value()).prop_map(|(i, v)| Edit::Replace(i, v)),
        (
            any::<prop::sample::Index>(),
            "(-?[0-9]{1,3}(/[0-9]{0,3}){0,2}|f|v|vn|vt|o|usemtl|mtllib)"
        )
            .prop_map(|(i, v)| Edit::Replace(i, v)),
        any::<prop::sample::Index>().prop_map(Edit::Delete),
        any::<prop::sample::Index>().prop_map(Edit::DuplicateLine),
    ]
}

/// Applies `edits` to `text`, token by token (whitespace and line ends are kept).
fn mutate(text: &str, edits: &[Edit]) -> String {
    let mut lines: Vec<Vec<String>> = text
        .lines()
        .map(|l| l.split(' ').map(str::to_owned).collect())
        .collect();
    for e in edits {
        let count: usize = lines.iter().map(Vec::len).sum();
        if count == 0 {
            break;
        }
        match e {
            Edit::DuplicateLine(i) => {
                let l = i.index(lines.len());
                let copy = lines[l].clone();
                lines.insert(l, copy);
            }
            Edit::Replace(i, _) | Edit::Delete(i) => {
                let mut k = i.index(count);
                let (l, t) = lines
                    .iter()
                    .enumerate()
                    .find_map(|(l, words)| {
                        if k < words.len() {
                            Some((l, k))
                        } else {
                            k -= words.len();
                            None
                        }
                    })
                    .unwrap();
                match e {
                    Edit::Replace(_, v) => lines[l][t] = v.clone(),
                    _ => {
                        lines[l].remove(t);
                    }
                }
            }
        }
    }
    lines
        .iter()
        .map(|w| w.join(" "))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Loads `path` as a scene: no panic, and an error names a file in `dir`.
fn check_loads(dir: &Path, path: &Path) {
    if let Err(e) = load_scene(path) {
        let message = e.to_string();
        assert!(
            message.contains(&dir.display().to_string()),
            "the error does not name the file: {message}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    #[test]
    fn random_mtl_statements_never_panic(lines in proptest::collection::vec(mtl_line(), 0..24)) {
        let text = format!("newmtl m\n{}", lines.join("\n"));
        if let Err(e) = parse_mtl(text.as_bytes(), Path::new("fuzz/m.mtl")) {
            prop_assert!(e.to_string().starts_with("fuzz/m.mtl:"), "{e}");
        }
    }

    #[test]
    fn random_mtl_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        if let Err(e) = parse_mtl(&bytes, Path::new("fuzz/m.mtl")) {
            prop_assert!(e.to_string().starts_with("fuzz/m.mtl:"), "{e}");
        }
    }

    #[test]
    fn mutated_cornell_box_obj_and_mtl_never_panic(
        obj_edits in proptest::collection::vec(edit(), 0..6),
        mtl_edits in proptest::collection::vec(edit(), 0..6),
        through_toml in any::<bool>(),
        crease in prop_oneof![Just(0.0f32), Just(89.0), Just(180.0), 0.0f32..180.0],
    ) {
        let dir = tempfile::tempdir().unwrap();
        let obj = dir.path().join("cbox.obj");
        std::fs::write(&obj, mutate(&data("cbox_area.obj"), &obj_edits)).unwrap();
        std::fs::write(dir.path().join("cbox.mtl"), mutate(&data("cbox.mtl"), &mtl_edits))
            .unwrap();
        if through_toml {
            let toml = dir.path().join("scene.toml");
            std::fs::write(
                &toml,
                format!(
                    "[[object]]\nmesh = {{ kind = \"obj\", file = \"cbox.obj\", crease = {crease} }}\n"
                ),
            )
            .unwrap();
            check_loads(dir.path(), &toml);
        } else {
            check_loads(dir.path(), &obj);
        }
    }
}
