//! illum renders one scene two ways and shows the difference: with OpenGL's fixed-function
//! *local* lighting model (ambient + diffuse + specular, on Vulkan) and with *global*
//! illumination from a CPU BVH path tracer. Both read the same [`scene::Scene`].

pub mod benchmark;
pub mod check;
pub mod compare;
pub mod image;
pub mod raster;
pub mod scene;
pub mod shading;
pub mod shard;
pub mod testing;
pub mod trace;
pub mod view;
