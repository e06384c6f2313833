//! MTL texture maps: `map_Kd` (diffuse, sRGB), `map_Ke` (emission, sRGB) and `map_d` (opacity,
//! linear), each `map_X [options] file` with the file relative to the MTL's folder. Of the
//! options, `-s u [v]` and `-o u [v]` become the texture matrix and `-clamp on` clamps to the
//! edge; the others (`-blendu`, `-mm`, `-bm`, ...) are skipped with their arguments.

use crate::scene::texture::{Sampler, Wrap};

/// A parsed map statement.
#[derive(Debug, Clone, PartialEq)]
pub struct MapStatement<'a> {
    pub file: &'a str,
    pub scale: [f32; 2],
    pub offset: [f32; 2],
    pub sampler: Sampler,
}

/// Options and how many words follow each (at most; numbers stop at the first non-number).
fn option_arity(option: &str) -> Option<usize> {
    Some(match option {
        "-blendu" | "-blendv" | "-cc" | "-clamp" | "-texres" | "-bm" | "-boost" | "-imfchan"
        | "-type" => 1,
        "-mm" => 2,
        "-o" | "-s" | "-t" => 3,
        _ => return None,
    })
}

/// `args` after the keyword; an error is the word at fault and a message.
pub fn parse_map<'a>(args: &[&'a str]) -> Result<MapStatement<'a>, (&'a str, String)> {
    let mut out = MapStatement {
        file: "",
        scale: [1.0, 1.0],
        offset: [0.0, 0.0],
        sampler: Sampler::default(),
    };
    let mut i = 0;
    while i < args.len() {
        let word = args[i];
        let Some(arity) = word.starts_with('-').then(|| option_arity(word)).flatten() else {
            // The file name is the rest of the line (names may contain spaces).
            out.file = word;
            if i + 1 < args.len() {
                return Err((args[i + 1], "a texture map takes one file name".into()));
            }
            return Ok(out);
        };
        let mut values = Vec::new();
        let numeric = matches!(
            word,
            "-o" | "-s" | "-t" | "-mm" | "-bm" | "-boost" | "-texres"
        );
        while values.len() < arity && i + 1 + values.len() < args.len() - 1 {
            let v = args[i + 1 + values.len()];
            if numeric && v.parse::<f32>().is_err() {
                break;
            }
            values.push(v);
        }
        if values.is_empty() {
            return Err((word, format!("`{word}` needs a value")));
        }
        let number = |k: usize| -> Result<f32, (&'a str, String)> {
            let v = values[k];
            v.parse::<f32>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or((v, format!("`{v}` is not a finite number")))
        };
        match word {
            "-s" | "-o" => {
                let u = number(0)?;
                let v = if values.len() > 1 { number(1)? } else { u };
                if word == "-s" {
                    out.scale = [u, v];
                } else {
                    out.offset = [u, v];
                }
            }
            "-clamp" => match values[0] {
                "on" => {
                    out.sampler.wrap_s = Wrap::ClampToEdge;
                    out.sampler.wrap_t = Wrap::ClampToEdge;
                }
                "off" => {}
                other => return Err((other, format!("`-clamp {other}`: expected on or off"))),
            },
            _ => {}
        }
        i += 1 + values.len();
    }
    Err((
        args.last().copied().unwrap_or(""),
        "needs a texture file name".into(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_before_the_file_set_the_texture_matrix_and_wrap() {
        let m = parse_map(&[
            "-s", "4", "2", "1", "-clamp", "on", "-bm", "0.5", "wood.png",
        ])
        .unwrap();
        assert_eq!(m.file, "wood.png");
        assert_eq!(m.scale, [4.0, 2.0]);
        assert_eq!(m.offset, [0.0, 0.0]);
        assert_eq!(m.sampler.wrap_s, Wrap::ClampToEdge);
        let m = parse_map(&["-o", "0.5", "t.jpg"]).unwrap();
        assert_eq!((m.file, m.offset), ("t.jpg", [0.5, 0.5]));
    }

    #[test]
    fn a_missing_file_or_a_bad_option_value_is_an_error() {
        assert!(parse_map(&["-s", "2"]).is_err());
        assert!(parse_map(&["-clamp", "maybe", "t.png"]).is_err());
        assert!(parse_map(&["a.png", "b.png"]).is_err());
    }
}
