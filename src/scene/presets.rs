//! Named material presets: the three materials of the lecture notes' table (black plastic,
//! brass, polished silver) and the classic OpenGL material table (McReynolds & Blythe,
//! *Advanced Graphics Programming Using OpenGL*, as popularised by many course notes).
//!
//! The table gives shininess as a fraction of OpenGL's maximum 128; the values here are that
//! fraction × 128, except where the notes print a value, which is taken exactly as printed
//! (brass 27.8974, polished silver 89.6, black plastic 32). Emission is zero and alpha 1 for all.
//! Names are kebab-case (`polished-silver`); lookups also accept snake case and spaces.

use glam::Vec3;

use super::Material;

/// One row of the table: name, ambient, diffuse, specular, shininess.
type Row = (&'static str, [f32; 3], [f32; 3], [f32; 3], f32);

/// Shininess fractions of the classic table, × 128.
const PLASTIC_N: f32 = 0.25 * 128.0;
const RUBBER_N: f32 = 0.078125 * 128.0;

#[rustfmt::skip]
const TABLE: &[Row] = &[
    // The notes' table, verbatim.
    ("black-plastic",   [0.0, 0.0, 0.0],            [0.01, 0.01, 0.01],             [0.5, 0.5, 0.5],                   32.0),
    ("brass",           [0.329412, 0.223529, 0.027451], [0.780392, 0.568627, 0.113725], [0.992157, 0.941176, 0.807843], 27.8974),
    ("polished-silver", [0.23125, 0.23125, 0.23125], [0.2775, 0.2775, 0.2775],      [0.773911, 0.773911, 0.773911],    89.6),
    // The classic OpenGL table.
    ("emerald",   [0.0215, 0.1745, 0.0215],    [0.07568, 0.61424, 0.07568], [0.633, 0.727811, 0.633],            0.6 * 128.0),
    ("jade",      [0.135, 0.2225, 0.1575],     [0.54, 0.89, 0.63],          [0.316228, 0.316228, 0.316228],      0.1 * 128.0),
    ("obsidian",  [0.05375, 0.05, 0.06625],    [0.18275, 0.17, 0.22525],    [0.332741, 0.328634, 0.346435],      0.3 * 128.0),
    ("pearl",     [0.25, 0.20725, 0.20725],    [1.0, 0.829, 0.829],         [0.296648, 0.296648, 0.296648],      0.088 * 128.0),
    ("ruby",      [0.1745, 0.01175, 0.01175],  [0.61424, 0.04136, 0.04136], [0.727811, 0.626959, 0.626959],      0.6 * 128.0),
    ("turquoise", [0.1, 0.18725, 0.1745],      [0.396, 0.74151, 0.69102],   [0.297254, 0.30829, 0.306678],       0.1 * 128.0),
    ("bronze",    [0.2125, 0.1275, 0.054],     [0.714, 0.4284, 0.18144],    [0.393548, 0.271906, 0.166721],      0.2 * 128.0),
    ("chrome",    [0.25, 0.25, 0.25],          [0.4, 0.4, 0.4],             [0.774597, 0.774597, 0.774597],      0.6 * 128.0),
    ("copper",    [0.19125, 0.0735, 0.0225],   [0.7038, 0.27048, 0.0828],   [0.256777, 0.137622, 0.086014],      0.1 * 128.0),
    ("gold",      [0.24725, 0.1995, 0.0745],   [0.75164, 0.60648, 0.22648], [0.628281, 0.555802, 0.366065],      0.4 * 128.0),
    ("pewter",    [0.105882, 0.058824, 0.113725], [0.427451, 0.470588, 0.541176], [0.333333, 0.333333, 0.521569], 9.84615),
    ("silver",    [0.19225, 0.19225, 0.19225], [0.50754, 0.50754, 0.50754], [0.508273, 0.508273, 0.508273],      0.4 * 128.0),
    ("cyan-plastic",   [0.0, 0.1, 0.06], [0.0, 0.509_803_9, 0.509_803_9], [0.501_960_8, 0.501_960_8, 0.501_960_8], PLASTIC_N),
    ("green-plastic",  [0.0, 0.0, 0.0],  [0.1, 0.35, 0.1],   [0.45, 0.55, 0.45], PLASTIC_N),
    ("red-plastic",    [0.0, 0.0, 0.0],  [0.5, 0.0, 0.0],    [0.7, 0.6, 0.6],    PLASTIC_N),
    ("white-plastic",  [0.0, 0.0, 0.0],  [0.55, 0.55, 0.55], [0.7, 0.7, 0.7],    PLASTIC_N),
    ("yellow-plastic", [0.0, 0.0, 0.0],  [0.5, 0.5, 0.0],    [0.6, 0.6, 0.5],    PLASTIC_N),
    ("black-rubber",   [0.02, 0.02, 0.02], [0.01, 0.01, 0.01], [0.4, 0.4, 0.4],   RUBBER_N),
    ("cyan-rubber",    [0.0, 0.05, 0.05],  [0.4, 0.5, 0.5],    [0.04, 0.7, 0.7],  RUBBER_N),
    ("green-rubber",   [0.0, 0.05, 0.0],   [0.4, 0.5, 0.4],    [0.04, 0.7, 0.04], RUBBER_N),
    ("red-rubber",     [0.05, 0.0, 0.0],   [0.5, 0.4, 0.4],    [0.7, 0.04, 0.04], RUBBER_N),
    ("white-rubber",   [0.05, 0.05, 0.05], [0.5, 0.5, 0.5],    [0.7, 0.7, 0.7],   RUBBER_N),
    ("yellow-rubber",  [0.05, 0.05, 0.0],  [0.5, 0.5, 0.4],    [0.7, 0.7, 0.04],  RUBBER_N),
];

fn material((_, ambient, diffuse, specular, shininess): &Row) -> Material {
    Material {
        ambient: Vec3::from_array(*ambient),
        diffuse: Vec3::from_array(*diffuse),
        specular: Vec3::from_array(*specular),
        emission: Vec3::ZERO,
        shininess: *shininess,
        alpha: 1.0,
        ..Default::default()
    }
}

/// The canonical (kebab-case) form of a preset name: lower case, `_` and spaces as `-`.
pub fn canonical_name(name: &str) -> String {
    name.trim()
        .chars()
        .map(|c| match c {
            '_' | ' ' => '-',
            c => c.to_ascii_lowercase(),
        })
        .collect()
}

/// The preset called `name` (`"polished-silver"`, `"polished_silver"`, `"Polished Silver"`).
pub fn preset(name: &str) -> Option<Material> {
    let name = canonical_name(name);
    TABLE.iter().find(|row| row.0 == name).map(material)
}

/// Every preset name, kebab-case, in table order (the notes' three first).
pub fn preset_names() -> impl ExactSizeIterator<Item = &'static str> {
    TABLE.iter().map(|row| row.0)
}

/// Every preset with its material, in table order.
pub fn presets() -> impl ExactSizeIterator<Item = (&'static str, Material)> {
    TABLE.iter().map(|row| (row.0, material(row)))
}

/// The table as aligned text, one preset per line, for `illum presets`.
pub fn preset_table() -> String {
    let rgb = |v: Vec3| format!("{:.6} {:.6} {:.6}", v.x, v.y, v.z);
    let mut out = format!(
        "{:<16} {:<26} {:<26} {:<26} {}\n",
        "name", "ambient", "diffuse", "specular", "shininess"
    );
    for (name, m) in presets() {
        out.push_str(&format!(
            "{:<16} {:<26} {:<26} {:<26} {}\n",
            name,
            rgb(m.ambient),
            rgb(m.diffuse),
            rgb(m.specular),
            m.shininess
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_canonical() {
        let names: Vec<_> = preset_names().collect();
        for (i, n) in names.iter().enumerate() {
            assert_eq!(canonical_name(n), *n);
            assert!(!names[i + 1..].contains(n), "duplicate preset {n}");
        }
        assert_eq!(names.len(), 26);
    }

    #[test]
    fn notes_table_exactly() {
        // Typed from the notes' "Adding Color" table: Ka, Kd, Ks, n.
        let notes = [
            (
                "black plastic",
                [0.0, 0.0, 0.0],
                [0.01, 0.01, 0.01],
                [0.5, 0.5, 0.5],
                32.0,
            ),
            (
                "brass",
                [0.329412, 0.223529, 0.027451],
                [0.780392, 0.568627, 0.113725],
                [0.992157, 0.941176, 0.807843],
                27.8974,
            ),
            (
                "polished silver",
                [0.23125, 0.23125, 0.23125],
                [0.2775, 0.2775, 0.2775],
                [0.773911, 0.773911, 0.773911],
                89.6,
            ),
        ];
        for (name, ka, kd, ks, n) in notes {
            let m = preset(name).unwrap();
            assert_eq!(m.ambient.to_array(), ka, "{name}");
            assert_eq!(m.diffuse.to_array(), kd, "{name}");
            assert_eq!(m.specular.to_array(), ks, "{name}");
            assert_eq!(m.shininess, n, "{name}");
            assert_eq!((m.emission, m.alpha), (Vec3::ZERO, 1.0));
        }
    }

    #[test]
    fn name_forms_resolve_to_the_same_preset() {
        let a = preset("polished-silver").expect("kebab");
        assert_eq!(preset("polished_silver"), Some(a.clone()));
        assert_eq!(preset("Polished Silver"), Some(a));
        assert_eq!(preset("polished-silverr"), None);
    }

    #[test]
    fn table_shininess_is_fraction_times_128() {
        // Classic table fractions, typed from the published table.
        for (name, fraction) in [
            ("gold", 0.4),
            ("jade", 0.1),
            ("pearl", 0.088),
            ("red-rubber", 0.078125),
        ] {
            let m = preset(name).unwrap();
            assert!((m.shininess - fraction * 128.0).abs() < 1e-4, "{name}");
        }
    }

    #[test]
    fn table_text_lists_every_preset() {
        let t = preset_table();
        assert_eq!(t.lines().count(), 1 + preset_names().len());
        assert!(t.contains("polished-silver"));
    }
}
