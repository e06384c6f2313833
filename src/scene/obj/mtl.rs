//! Wavefront MTL, read here rather than by tobj: tobj 4 panics on a colour with fewer than three
//! numbers (`Kd 1`), which the format allows, and its errors name neither the file nor the line.
//!
//! What is read, per `newmtl`: `Ka`, `Kd`, `Ks`, `Ke` as `r [g b]` (g and b default to r),
//! `Ns`, `d` (with an optional `-halo`) and `Tr` (alpha = 1 − Tr, when there is no `d`). The
//! other statements of the format (`Tf`, `Ni`, `illum`, `sharpness`, the PBR extension's `Pr`,
//! `Pm`, …, and the texture maps other than `map_Kd`, `map_Ke`, `map_d`, which are loaded: see
//! `mtl_maps.rs`) are checked for well-formed arguments and otherwise ignored;
//! statements the format does not define are ignored with one warning per file. A malformed
//! line is an error naming the file, the line and the column.

use std::path::Path;
use std::sync::Arc;

use super::super::texture::{ColorSpace, MaterialTextures, Texture, load_texture_image};
use super::super::{Material, SceneError};
use super::mtl_maps::parse_map;

/// The materials of an MTL file in file order, each with its `newmtl` name.
pub fn parse_mtl(bytes: &[u8], path: &Path) -> Result<Vec<(String, Material)>, SceneError> {
    let mut reader = Reader {
        path,
        materials: Vec::new(),
        current: None,
        unknown: Vec::new(),
    };
    for (i, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let line_no = i + 1;
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        let line = std::str::from_utf8(raw).map_err(|e| SceneError::Parse {
            path: path.to_path_buf(),
            line: line_no,
            column: e.valid_up_to() + 1,
            message: "MTL: not UTF-8 text".into(),
        })?;
        reader.line(line, line_no)?;
    }
    reader.finish_material();
    if !reader.unknown.is_empty() {
        log::warn!(
            "{}: MTL statements ignored: {}",
            path.display(),
            reader.unknown.join(", ")
        );
    }
    Ok(reader.materials)
}

/// One material being read: what `d` and `Tr` said are kept apart so that `d` wins.
struct Current {
    name: String,
    material: Material,
    dissolve: Option<f32>,
    transparency: Option<f32>,
    textures: MaterialTextures,
}

struct Reader<'a> {
    path: &'a Path,
    materials: Vec<(String, Material)>,
    current: Option<Current>,
    unknown: Vec<String>,
}

/// A statement's words and where each starts (1-based column), for messages.
struct Words<'l> {
    line: &'l str,
    keyword: &'l str,
    args: Vec<&'l str>,
    line_no: usize,
}

impl Words<'_> {
    fn column(&self, word: &str) -> usize {
        let offset = word.as_ptr() as usize - self.line.as_ptr() as usize;
        self.line[..offset].chars().count() + 1
    }
}

impl Reader<'_> {
    fn error(&self, w: &Words, at: &str, message: String) -> SceneError {
        SceneError::Parse {
            path: self.path.to_path_buf(),
            line: w.line_no,
            column: w.column(at),
            message: format!("MTL: `{}`: {message}", w.keyword),
        }
    }

    fn finish_material(&mut self) {
        if let Some(c) = self.current.take() {
            let mut m = c.material;
            if let Some(alpha) = c.dissolve.or(c.transparency.map(|tr| 1.0 - tr)) {
                m.alpha = alpha;
            }
            if !c.textures.is_empty() {
                m.textures = Some(Arc::new(c.textures));
            }
            self.materials.push((c.name, m));
        }
    }

    fn line(&mut self, line: &str, line_no: usize) -> Result<(), SceneError> {
        let mut words = line.split_whitespace();
        let Some(keyword) = words.next() else {
            return Ok(());
        };
        if keyword.starts_with('#') {
            return Ok(());
        }
        let w = Words {
            line,
            keyword,
            args: words.collect(),
            line_no,
        };
        match keyword {
            "newmtl" => {
                self.finish_material();
                // Names may contain spaces: the rest of the line.
                let name = line.trim_start()[keyword.len()..].trim();
                if name.is_empty() {
                    return Err(self.error(&w, keyword, "needs a material name".into()));
                }
                self.current = Some(Current {
                    name: name.to_owned(),
                    material: Material::default(),
                    dissolve: None,
                    transparency: None,
                    textures: MaterialTextures::default(),
                });
            }
            "Ka" | "Kd" | "Ks" | "Ke" => {
                let c = self.rgb(&w)?;
                let m = &mut self.material(&w)?.material;
                match keyword {
                    "Ka" => m.ambient = c,
                    "Kd" => m.diffuse = c,
                    "Ks" => m.specular = c,
                    _ => m.emission = c,
                }
            }
            "Tf" | "Kt" => {
                // Not mapped; spectral and CIE XYZ forms are allowed here as the format says.
                match w.args.first().copied() {
                    Some("spectral") if w.args.len() >= 2 => {}
                    Some("xyz") => {
                        self.numbers(&w, &w.args[1..], 1, 3)?;
                    }
                    _ => {
                        self.numbers(&w, &w.args, 1, 3)?;
                    }
                }
                self.material(&w)?;
            }
            "Ns" => {
                let x = self.number(&w)?;
                if x < 0.0 {
                    return Err(self.error(&w, w.args[0], format!("{x} is negative")));
                }
                self.material(&w)?.material.shininess = x;
            }
            "d" => {
                let args = match w.args.first() {
                    Some(&"-halo") => &w.args[1..],
                    _ => &w.args[..],
                };
                let x = self.numbers(&w, args, 1, 1)?[0];
                self.unit(&w, args[0], x)?;
                self.material(&w)?.dissolve = Some(x);
            }
            "Tr" => {
                let x = self.number(&w)?;
                self.unit(&w, w.args[0], x)?;
                self.material(&w)?.transparency = Some(x);
            }
            "Ni" | "sharpness" | "Pr" | "Pm" | "Ps" | "Pc" | "Pcr" | "aniso" | "anisor" => {
                self.number(&w)?;
                self.material(&w)?;
            }
            "illum" => {
                let word = self.one(&w)?;
                if !word.parse::<u8>().is_ok_and(|m| m <= 10) {
                    return Err(self.error(
                        &w,
                        word,
                        format!("`{word}` is not an illumination model 0 to 10"),
                    ));
                }
                self.material(&w)?;
            }
            "map_Kd" | "map_Ke" | "map_d" => {
                if w.args.is_empty() {
                    return Err(self.error(&w, keyword, "needs a texture file name".into()));
                }
                let map = parse_map(&w.args).map_err(|(at, m)| self.error(&w, at, m))?;
                let space = if keyword == "map_d" {
                    ColorSpace::Linear
                } else {
                    ColorSpace::Srgb
                };
                let file = self.path.parent().unwrap_or(Path::new("")).join(map.file);
                let field = format!("line {}: {keyword}", w.line_no);
                let name = self.material(&w)?.name.clone();
                let image = load_texture_image(&file, space, self.path, &field, &name)?;
                let texture = Some(Texture {
                    image: Arc::new(image),
                    sampler: map.sampler,
                    uv_set: 0,
                    uv_scale: map.scale,
                    uv_offset: map.offset,
                    uv_rotation: 0.0,
                });
                let t = &mut self.material(&w)?.textures;
                match keyword {
                    "map_Kd" => t.diffuse = texture,
                    "map_Ke" => t.emission = texture,
                    _ => {
                        t.opacity = texture;
                        // illum does not blend: a dissolve map is a cut-out at half, as glTF's
                        // BLEND is drawn as MASK at 0.5.
                        t.alpha_cutoff = Some(0.5);
                    }
                }
            }
            k if k.starts_with("map_")
                || matches!(k, "bump" | "disp" | "decal" | "refl" | "norm") =>
            {
                // Textures are not drawn; the statement must still name a file.
                if w.args.is_empty() {
                    return Err(self.error(&w, keyword, "needs a texture file name".into()));
                }
                self.material(&w)?;
            }
            k => {
                if !self.unknown.iter().any(|u| u == k) && self.unknown.len() < 8 {
                    self.unknown.push(k.to_owned());
                }
            }
        }
        Ok(())
    }

    fn material(&mut self, w: &Words) -> Result<&mut Current, SceneError> {
        if self.current.is_none() {
            return Err(self.error(w, w.keyword, "comes before any `newmtl`".into()));
        }
        Ok(self.current.as_mut().expect("checked above"))
    }

    /// `r [g b]`: one to three finite, non-negative numbers; g and b default to r.
    fn rgb(&self, w: &Words) -> Result<glam::Vec3, SceneError> {
        if let Some(&form @ ("spectral" | "xyz")) = w.args.first() {
            return Err(self.error(
                w,
                form,
                format!("`{form}` colours are not supported; give `r g b`"),
            ));
        }
        let v = self.numbers(w, &w.args, 1, 3)?;
        for (x, word) in v.iter().zip(&w.args) {
            if *x < 0.0 {
                return Err(self.error(w, word, format!("colour component {x} is negative")));
            }
        }
        let r = v[0];
        Ok(glam::Vec3::new(
            r,
            v.get(1).copied().unwrap_or(r),
            v.get(2).copied().unwrap_or(r),
        ))
    }

    fn one<'w>(&self, w: &Words<'w>) -> Result<&'w str, SceneError> {
        match w.args[..] {
            [word] => Ok(word),
            [] => Err(self.error(w, w.keyword, "needs a value".into())),
            [_, extra, ..] => Err(self.error(w, extra, "takes one value".into())),
        }
    }

    fn number(&self, w: &Words) -> Result<f32, SceneError> {
        Ok(self.numbers(w, &w.args, 1, 1)?[0])
    }

    /// `min..=max` finite numbers.
    fn numbers(
        &self,
        w: &Words,
        args: &[&str],
        min: usize,
        max: usize,
    ) -> Result<Vec<f32>, SceneError> {
        if args.len() < min {
            let at = args.last().copied().unwrap_or(w.keyword);
            return Err(self.error(w, at, format!("needs at least {min} number(s)")));
        }
        if args.len() > max {
            return Err(self.error(w, args[max], format!("takes at most {max} number(s)")));
        }
        args.iter()
            .map(|word| match word.parse::<f32>() {
                Ok(x) if x.is_finite() => Ok(x),
                Ok(_) => Err(self.error(w, word, format!("`{word}` is not a finite number"))),
                Err(_) => Err(self.error(w, word, format!("`{word}` is not a number"))),
            })
            .collect()
    }

    fn unit(&self, w: &Words, word: &str, x: f32) -> Result<(), SceneError> {
        if (0.0..=1.0).contains(&x) {
            Ok(())
        } else {
            Err(self.error(w, word, format!("{x} is outside [0, 1]")))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn parse(text: &str) -> Result<Vec<(String, Material)>, String> {
        parse_mtl(text.as_bytes(), Path::new("lib/m.mtl")).map_err(|e| e.to_string())
    }

    #[test]
    fn short_colours_repeat_their_first_number() {
        let m = parse("newmtl a\nKd 0.5\nKs 0\nKa 0.1 0.2\nKe 1 2 3\nTf 1\n").unwrap();
        let (name, m) = &m[0];
        assert_eq!(name, "a");
        assert_eq!(m.diffuse, Vec3::splat(0.5));
        assert_eq!(m.specular, Vec3::ZERO);
        assert_eq!(m.ambient, Vec3::new(0.1, 0.2, 0.1));
        assert_eq!(m.emission, Vec3::new(1.0, 2.0, 3.0));
    }

    #[test]
    fn d_wins_over_tr_in_either_order() {
        let m = parse("newmtl a\nTr 0.75\nd -halo 0.5\nnewmtl b\nTr 0.75\n").unwrap();
        assert_eq!((m[0].1.alpha, m[1].1.alpha), (0.5, 0.25));
    }

    #[test]
    fn malformed_lines_name_the_file_line_and_column() {
        for (text, want) in [
            (
                "newmtl a\nKd 1 x\n",
                "lib/m.mtl:2:6: MTL: `Kd`: `x` is not a number",
            ),
            (
                "newmtl a\n\nKs\n",
                "lib/m.mtl:3:1: MTL: `Ks`: needs at least 1 number(s)",
            ),
            (
                "newmtl a\nKd 1 1 1 1\n",
                "lib/m.mtl:2:10: MTL: `Kd`: takes at most 3",
            ),
            (
                "newmtl a\nNs 1e39\n",
                "lib/m.mtl:2:4: MTL: `Ns`: `1e39` is not a finite",
            ),
            (
                "newmtl a\n  d 2\n",
                "lib/m.mtl:2:5: MTL: `d`: 2 is outside [0, 1]",
            ),
            (
                "Kd 1\n",
                "lib/m.mtl:1:1: MTL: `Kd`: comes before any `newmtl`",
            ),
            (
                "newmtl\n",
                "lib/m.mtl:1:1: MTL: `newmtl`: needs a material name",
            ),
            (
                "newmtl a\nKd -1\n",
                "lib/m.mtl:2:4: MTL: `Kd`: colour component -1",
            ),
            (
                "newmtl a\nillum 11\n",
                "lib/m.mtl:2:7: MTL: `illum`: `11` is not",
            ),
            (
                "newmtl a\nmap_Kd\n",
                "lib/m.mtl:2:1: MTL: `map_Kd`: needs a texture",
            ),
            (
                "newmtl a\nKd xyz 1\n",
                "lib/m.mtl:2:4: MTL: `Kd`: `xyz` colours",
            ),
        ] {
            let e = parse(text).unwrap_err();
            assert!(e.starts_with(want), "{text:?}: {e}");
        }
        let e = parse_mtl(b"newmtl a\nKd \xff\n", Path::new("m.mtl"))
            .unwrap_err()
            .to_string();
        assert_eq!(e, "m.mtl:2:4: MTL: not UTF-8 text");
    }

    #[test]
    fn unknown_statements_and_comments_are_ignored() {
        let m = parse("# c\nnewmtl a b\n  # indented\nKm 3\nNi 1.5\nillum 2\nmap_Ks t.png\n");
        assert_eq!(m.unwrap()[0].0, "a b");
    }
}
