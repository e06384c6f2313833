//! The display options (`--exposure`, `--tonemap`, `--encoding`) shared by `render` and
//! `compare`: one clap definition, flattened into each command.

use clap::Args;
use illum::image::{DisplayTransform, Encoding, Tonemap};

use super::choices::{EncodingArg, TonemapArg};
use super::values;

/// How linear values become PNG code values (and the report's initial display).
#[derive(Debug, Clone, Args)]
pub struct DisplayArgs {
    /// PNG: exposure in stops (values are multiplied by 2^EXPOSURE).
    #[arg(
        long,
        default_value_t = 0.0,
        allow_negative_numbers = true,
        value_parser = values::finite_f32,
        help_heading = "Output"
    )]
    pub exposure: f32,
    /// PNG: tone map.
    #[arg(long, value_enum, default_value_t = TonemapArg::Clamp, help_heading = "Output")]
    pub tonemap: TonemapArg,
    /// PNG: `linear` writes values as OpenGL did (no gamma); `srgb` applies the sRGB curve.
    #[arg(long, value_enum, default_value_t = EncodingArg::Linear, help_heading = "Output")]
    pub encoding: EncodingArg,
}

impl DisplayArgs {
    pub fn transform(&self) -> DisplayTransform {
        DisplayTransform {
            exposure: self.exposure,
            tonemap: match self.tonemap {
                TonemapArg::Clamp => Tonemap::Clamp,
                TonemapArg::Reinhard => Tonemap::Reinhard,
                TonemapArg::Aces => Tonemap::Aces,
            },
            encoding: match self.encoding {
                EncodingArg::Linear => Encoding::Linear,
                EncodingArg::Srgb => Encoding::Srgb,
            },
        }
    }
}
