//! What `illum` accepts: subcommands, their flags and the help text with examples.

use std::path::PathBuf;
use std::time::Duration;

use clap::{Args, Parser, Subcommand, ValueEnum};

use super::values;

const EXAMPLES: &str = "\
Examples:
  illum                                   render the built-in scene both ways into ./out/
  illum render scenes/cbox-area.toml      local and global images into ./out/
  illum render scenes/spotlight.toml --mode local -o spot.png --shading phong
  illum render scenes/cbox-area.toml --mode global --spp 256 -o cbox.exr
  illum render scene.gltf --mode global --time 30s --target-error 0.01
  illum render scenes/cbox-area.toml --spp 256 --samples 0..128 -o part0.exr   one shard
  illum merge part0.exr part1.exr -o cbox.exr   the one-machine image, bit for bit
  illum render scenes/turntable.toml --frames 0..36 -o out/frame-####.png   an animation
  illum compare scenes/cbox-point.toml -o cmp   local vs global: images, metrics, report.html
  illum info scenes/default.toml          what the scene uses (lights, features, triangles)
  illum presets                           the material table
  illum devices                           the Vulkan devices illum can use
  illum view scenes/spotlight.toml        orbit and edit it, local and global side by side";

#[derive(Debug, Parser)]
#[command(name = "illum", version, about, long_about = None, after_help = EXAMPLES)]
pub struct Cli {
    /// More log output (-v info, -vv debug, -vvv trace); RUST_LOG overrides.
    #[arg(
        short,
        long,
        action = clap::ArgAction::Count,
        global = true,
        help_heading = "Global options"
    )]
    pub verbose: u8,
    /// Only errors.
    #[arg(short, long, global = true, help_heading = "Global options")]
    pub quiet: bool,
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Render a scene (TOML, OBJ, glTF) locally, globally or both.
    #[command(after_help = EXAMPLES)]
    Render(RenderArgs),
    /// Print what a scene contains and which renderer features it needs.
    Info {
        scene: PathBuf,
        /// Machine-readable output.
        #[arg(long)]
        json: bool,
    },
    /// Print the named material presets (the notes' table and the classic OpenGL table).
    Presets {
        #[arg(long)]
        json: bool,
    },
    /// List the Vulkan devices and which one `--device` would pick.
    Devices,
    /// Render locally and globally, compare, and write images, summary.json and report.html.
    Compare(super::compare::CompareArgs),
    /// Run time against error: the path tracer by spp and the local model by shading and
    /// tessellation, against a converged reference; CSV and log-log chart into DIR.
    Bench(super::bench::BenchArgs),
    /// Render and compare with a reference image; exit 0 on match, 1 on mismatch or error,
    /// 2 on bad usage.
    Check(super::check::CheckArgs),
    /// Merge the partial EXRs of a sharded render (`render --samples A..B` / `--tile I/N`)
    /// into the image one machine would have rendered, bit for bit.
    Merge(super::shard::MergeArgs),
    /// Open a window: orbit the scene, edit it live and watch the local model and the path
    /// tracer side by side (needs a display; `illum render` works without one).
    View(super::view::ViewArgs),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Mode {
    /// OpenGL's fixed-function lighting on Vulkan.
    Local,
    /// Global illumination with the CPU path tracer.
    Global,
    /// Both, one image each.
    Both,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ShadingArg {
    Flat,
    Gouraud,
    Phong,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TonemapArg {
    Clamp,
    Reinhard,
    Aces,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum EncodingArg {
    Linear,
    Srgb,
}

#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Scene file: .toml (illum's format), .obj (+ .mtl), .gltf or .glb.
    pub scene: PathBuf,
    /// More scenes, rendered one after another with the same options (`-o` then needs
    /// `{scene}`, replaced by each scene's name).
    pub more_scenes: Vec<PathBuf>,
    #[arg(long, value_enum, default_value_t = Mode::Both)]
    pub mode: Mode,
    /// Output file, .png or .exr. With `--mode both`, `-local` and `-global` are inserted before
    /// the extension. Default: ./out/NAME-local.{png,exr} and ./out/NAME-global.{png,exr}.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Image width (overrides the scene's; alone, the height keeps the scene's aspect ratio).
    #[arg(long, value_parser = values::image_side())]
    pub width: Option<u32>,
    /// Image height (overrides the scene's; alone, the width keeps the scene's aspect ratio).
    #[arg(long, value_parser = values::image_side())]
    pub height: Option<u32>,

    /// Local: shading of objects without their own override [default: the scene's
    /// `shading`, gouraud unless it says].
    #[arg(long, value_enum, help_heading = "Local (Vulkan)")]
    pub shading: Option<ShadingArg>,
    /// Local: Vulkan device index or part of its name (see `illum devices`).
    #[arg(long, help_heading = "Local (Vulkan)")]
    pub device: Option<String>,
    /// Local: multisampling, 1, 4 or 8 samples per pixel.
    #[arg(long, default_value_t = 1, value_parser = parse_msaa, help_heading = "Local (Vulkan)")]
    pub msaa: u32,
    /// Local: keep values above 1 (the default for EXR output).
    #[arg(long, conflicts_with = "clamp", help_heading = "Local (Vulkan)")]
    pub hdr: bool,
    /// Local: clamp colours to [0, 1] per vertex as OpenGL does (the default for PNG output).
    #[arg(long, help_heading = "Local (Vulkan)")]
    pub clamp: bool,
    /// Local: add position, normal and depth layers to EXR output.
    #[arg(long, help_heading = "Local (Vulkan)")]
    pub aov: bool,
    /// Local: colour attachment: auto (rgba16 when clamped, rgba32f for HDR), rgba32f, or
    /// rgba16 / rgba8 (clamped only; faster on lavapipe).
    #[arg(long, default_value = "auto", help_heading = "Local (Vulkan)")]
    pub color_format: illum::raster::ColorFormat,
    /// Local: enable the Khronos validation layer (on by default in debug builds).
    #[arg(long, help_heading = "Local (Vulkan)")]
    pub validate: bool,

    /// Global: samples per pixel; 0 = until --time or --target-error [default: the scene's
    /// `spp`, 64 unless it says].
    #[arg(long, help_heading = "Global (path tracer)")]
    pub spp: Option<u32>,
    /// Global: stop after this long, e.g. 30s, 2m, 500ms.
    #[arg(long, value_parser = values::positive_duration, help_heading = "Global (path tracer)")]
    pub time: Option<Duration>,
    /// Global: stop when the relative standard error of the image mean falls below this.
    #[arg(long, value_parser = values::positive_f64, help_heading = "Global (path tracer)")]
    pub target_error: Option<f64>,
    /// Global: worker threads, 1 to 4096 (default: every core; at most as many as there are
    /// cores run); the image does not depend on it.
    #[arg(long, value_parser = values::threads(), help_heading = "Global (path tracer)")]
    pub threads: Option<usize>,
    /// Global: path segments from the camera, 1 = emitters only, 2 = direct lighting
    /// [default: the scene's `max_depth`, 8 unless it says].
    #[arg(long, value_parser = values::at_least_one(), help_heading = "Global (path tracer)")]
    pub max_depth: Option<u32>,
    /// Global: seed of the sample sequences [default: the scene's `seed`, 0 unless it says].
    #[arg(long, help_heading = "Global (path tracer)")]
    pub seed: Option<u64>,
    /// Global: clamp each sample's largest channel to this (removes fireflies; biased).
    #[arg(long, value_parser = values::positive_f32, help_heading = "Global (path tracer)")]
    pub clamp_fireflies: Option<f32>,
    /// Global: stop sampling a pixel once its relative standard error is below this.
    #[arg(long, value_parser = values::positive_f32, help_heading = "Global (path tracer)")]
    pub adaptive: Option<f32>,
    /// Global: treat --spp as the image mean and give half of it to every pixel, the rest
    /// where the estimated error is largest (lower error for the same samples).
    #[arg(long, help_heading = "Global (path tracer)")]
    pub distribute: bool,
    /// Global: add the local model's ambient terms (a hybrid, non-physical view).
    #[arg(long, help_heading = "Global (path tracer)")]
    pub keep_ambient: bool,
    /// Global: no progress bar.
    #[arg(long, help_heading = "Global (path tracer)")]
    pub no_progress: bool,
    /// Shard: render only samples A..B of every pixel (of --spp in all; multiples of 8, or B
    /// = spp) into a partial EXR for `illum merge`.
    #[arg(long, value_name = "A..B", value_parser = values::sample_range, help_heading = "Shards")]
    pub samples: Option<(u32, u32)>,
    /// Shard: render only row band I of N (0-based) into a partial EXR for `illum merge`.
    #[arg(long, value_name = "I/N", value_parser = values::tile, help_heading = "Shards")]
    pub tile: Option<(u32, u32)>,

    /// Animation: render frames A..B of the scene's camera path (half-open: A to B-1; `all`:
    /// the scene's `first_frame` and `frame_count`); `#`s in -o are the frame number
    /// (out/frame-####.png).
    #[arg(long, value_name = "A..B|all", value_parser = super::frames::parse_frames, help_heading = "Animation")]
    pub frames: Option<super::frames::Frames>,

    #[command(flatten)]
    pub display: super::display::DisplayArgs,
    /// PNG: bits per channel.
    #[arg(long, default_value_t = 8, value_parser = parse_bits, help_heading = "Output")]
    pub bits: u8,
    /// EXR: 16-bit half floats instead of 32-bit.
    #[arg(long, help_heading = "Output")]
    pub half: bool,
}

impl RenderArgs {
    /// Combinations of local-renderer options that cannot work, refused before anything is
    /// loaded or rendered (exit 2 with the usage line).
    pub fn check_combinations(&self) -> Result<(), clap::Error> {
        use clap::error::ErrorKind;
        if self.hdr && !self.color_format.is_hdr() {
            return Err(values::usage_error(
                Some("render"),
                ErrorKind::ArgumentConflict,
                format!(
                    "--hdr keeps values above 1, but --color-format {} holds only [0, 1]: use \
                     --color-format rgba32f (or auto)",
                    format!("{:?}", self.color_format).to_lowercase()
                ),
            ));
        }
        if self.aov && self.msaa > 1 {
            return Err(values::usage_error(
                Some("render"),
                ErrorKind::ArgumentConflict,
                format!(
                    "--aov needs --msaa 1 (averaged positions and normals are meaningless), \
                     not --msaa {}",
                    self.msaa
                ),
            ));
        }
        Ok(())
    }
}

fn parse_msaa(s: &str) -> Result<u32, String> {
    match s {
        "1" => Ok(1),
        "4" => Ok(4),
        "8" => Ok(8),
        _ => Err(format!("`{s}` is not 1, 4 or 8")),
    }
}

fn parse_bits(s: &str) -> Result<u8, String> {
    match s {
        "8" => Ok(8),
        "16" => Ok(16),
        _ => Err(format!("`{s}` is not 8 or 16")),
    }
}
