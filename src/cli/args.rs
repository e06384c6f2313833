//! What `illum` accepts: subcommands, their flags and the help text with examples.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

use super::choices::Mode;
use super::values;

/// Every line that starts with `illum` is run by tests/help_examples.rs (a `\` at the end
/// continues it); keep each line within 80 columns, as clap does not wrap after_help text
/// without mangling it.
const EXAMPLES: &str = "\
Examples:
  # the built-in scene both ways into ./out/
  illum
  # local and global images into ./out/
  illum render scenes/cbox-area.toml
  illum render scenes/spotlight.toml --mode local -o spot.png --shading phong
  illum render scenes/cbox-area.toml --mode global --spp 256 -o cbox.exr
  # a glTF scene for 30 s at most, or until the error is 1 %
  illum render tests/data/blender-lambert/box.gltf --mode global \\
      --time 30s --target-error 0.01
  # any scene key from the command line (docs/scene-format.md spells them)
  illum render scenes/spotlight.toml --set camera.fovy=30 \\
      --set 'light[0].diffuse=[1, 0.5, 0.2]' --set render.spp=16
  # two shards of one render, merged into the image one machine renders
  illum render scenes/cbox-area.toml --spp 256 --samples 0..128 -o part0.exr
  illum render scenes/cbox-area.toml --spp 256 --samples 128..256 -o part1.exr
  illum merge part0.exr part1.exr -o cbox.exr
  # local vs global: images, metrics, report.html
  illum compare scenes/cbox-point.toml -o cmp
  # what the scene uses (lights, features, triangles)
  illum info scenes/default.toml
  # the material table, and the Vulkan devices illum can use
  illum presets
  illum devices
  # frames 0 to 3 of the scene's turntable, one PNG each
  illum render scenes/turntable.toml --frames 0..4 -o out/frame-####.png
  # orbit and edit it, local and global side by side (needs a display)
  illum view scenes/spotlight.toml";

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
    // With no subcommand: changes to the built-in scene.
    #[command(flatten)]
    pub set: super::scene_flags::SetFlags,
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
        /// Scene file: .toml (illum's format), .obj (+ .mtl), .gltf or .glb.
        scene: PathBuf,
        #[command(flatten)]
        set: super::scene_flags::SetFlags,
        /// Machine-readable output.
        #[arg(long)]
        json: bool,
    },
    /// Print the named material presets (the notes' table and the classic OpenGL table).
    Presets {
        /// Machine-readable output: each preset's ambient, diffuse, specular, emission,
        /// shininess and alpha by name.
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
    Merge(MergeArgs),
    /// Open a window: orbit the scene, edit it live and watch the local model and the path
    /// tracer side by side (needs a display; `illum render` works without one).
    View(super::view::ViewArgs),
}

#[derive(Debug, Clone, Args)]
pub struct RenderArgs {
    /// Scene file: .toml (illum's format), .obj (+ .mtl), .gltf or .glb (or a list of jobs:
    /// --manifest).
    #[arg(required_unless_present = "manifest")]
    pub scene: Option<PathBuf>,
    #[command(flatten)]
    pub set: super::scene_flags::SetFlags,
    /// More scenes, rendered one after another with the same options (`-o` then needs
    /// `{scene}`, replaced by each scene's name).
    pub more_scenes: Vec<PathBuf>,
    /// Which renderers: `both` writes one image of each. (`illum check` compares one image
    /// with one reference, so its --mode is local or global, local by default.)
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

    #[command(flatten)]
    pub local: super::render_flags::LocalFlags,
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
    #[command(flatten)]
    pub path: super::render_flags::PathFlags,
    #[command(flatten)]
    pub sampling: super::render_flags::SamplingFlags,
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

    /// A list of renders instead of SCENE: `[[job]]` tables of scene, output, frames, mode,
    /// width, height, spp, seed and set (docs/distributed.md, "Render manifests").
    #[arg(
        long,
        conflicts_with_all = [
            "scene", "more_scenes", "output", "frames", "mode", "width", "height", "spp", "seed",
        ],
        help_heading = "Manifests"
    )]
    pub manifest: Option<PathBuf>,
    /// Render only the manifest's jobs whose index i (0-based, in file order) has i mod N = I.
    #[arg(long, value_name = "I/N", value_parser = values::tile, requires = "manifest", help_heading = "Manifests")]
    pub shard: Option<(u32, u32)>,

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
        if self.aov && self.local.msaa > 1 {
            return Err(values::usage_error(
                Some("render"),
                ErrorKind::ArgumentConflict,
                format!(
                    "--aov needs --msaa 1 (averaged positions and normals are meaningless), \
                     not --msaa {}",
                    self.local.msaa
                ),
            ));
        }
        Ok(())
    }
}

fn parse_bits(s: &str) -> Result<u8, String> {
    match s {
        "8" => Ok(8),
        "16" => Ok(16),
        _ => Err(format!("`{s}` is not 8 or 16")),
    }
}

#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The partial EXRs, in any order.
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// The image, .exr (with the AOV layers, as `render -o X.exr` writes) or .png.
    #[arg(short, long)]
    pub output: PathBuf,
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    /// Every argument, positional ones included, says what it is in `--help`.
    #[test]
    fn every_argument_of_every_command_has_help() {
        fn walk(cmd: &clap::Command, path: &str, missing: &mut Vec<String>) {
            for arg in cmd.get_arguments() {
                let builtin = matches!(arg.get_id().as_str(), "help" | "version");
                if !builtin && !arg.is_hide_set() && arg.get_help().is_none() {
                    missing.push(format!("{path} {}", arg.get_id()));
                }
            }
            for sub in cmd.get_subcommands() {
                walk(sub, &format!("{path} {}", sub.get_name()), missing);
            }
        }
        let mut missing = Vec::new();
        walk(&super::Cli::command(), "illum", &mut missing);
        assert!(missing.is_empty(), "arguments without help: {missing:?}");
    }
}
