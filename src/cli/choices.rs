//! The values of the flags that several subcommands share: `--mode`, `--shading`, `--tonemap`
//! and `--encoding`.

use clap::ValueEnum;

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
