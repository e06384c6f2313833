//! Compiles `shaders/local.{vert,frag}` (GLSL 450) to SPIR-V with naga, once per shader
//! variant (see `src/raster/variant_flags.rs`), and `shaders/light_vertices.comp` once per
//! PRELIT variant, into `OUT_DIR/shaders/`, and writes `OUT_DIR/shader_table.rs`, which
//! `src/raster/variant.rs` includes.
//!
//! naga has no `#include`: `#include "name"` lines are spliced in from `shaders/include/`, with
//! a map from spliced lines back to `file:line`, so a shader error fails the build naming the
//! source line it came from.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

include!("src/raster/variant_flags.rs");

/// A shader source after splicing includes, with the origin of every line.
struct Spliced {
    text: String,
    origin: Vec<(PathBuf, usize)>,
}

fn splice(path: &Path, include_dir: &Path) -> Spliced {
    let source =
        std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut out = Spliced {
        text: String::new(),
        origin: Vec::new(),
    };
    for (i, line) in source.lines().enumerate() {
        let trimmed = line.trim();
        if let Some(rest) = trimmed.strip_prefix("#include") {
            let name = rest.trim().trim_matches('"');
            let inc = include_dir.join(name);
            let inner = splice(&inc, include_dir);
            // `#line` keeps naga's own line numbers meaningful too; `origin` maps exactly.
            out.text.push_str("#line 1\n");
            out.origin.push((inc.clone(), 0));
            out.text.push_str(&inner.text);
            out.origin.extend(inner.origin);
            out.text.push_str(&format!("#line {}\n", i + 2));
            out.origin.push((path.to_path_buf(), i + 1));
        } else {
            out.text.push_str(line);
            out.text.push('\n');
            out.origin.push((path.to_path_buf(), i + 1));
        }
    }
    out
}

impl Spliced {
    fn locate(&self, span: naga::Span) -> String {
        if span == naga::Span::default() {
            return "(no location)".into();
        }
        let loc = span.location(&self.text);
        match self.origin.get(loc.line_number as usize - 1) {
            Some((file, line)) => {
                format!("{}:{line}:{}", file.display(), loc.line_position)
            }
            None => format!("spliced line {}", loc.line_number),
        }
    }
}

fn compile(
    src: &Spliced,
    stage: naga::ShaderStage,
    defines: &[&str],
    variant: &str,
) -> Result<Vec<u32>, String> {
    let mut options = naga::front::glsl::Options::from(stage);
    for d in defines {
        options.defines.insert((*d).to_string(), "1".to_string());
    }
    let module = naga::front::glsl::Frontend::default()
        .parse(&options, &src.text)
        .map_err(|errs| {
            errs.errors
                .iter()
                .map(|e| format!("{}: {} [variant {variant}]", src.locate(e.meta), e.kind))
                .collect::<Vec<_>>()
                .join("\n")
        })?;
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::IMMEDIATES,
    )
    .validate(&module)
    .map_err(|e| {
        let at: Vec<String> = e
            .spans()
            .map(|(span, label)| format!("{} ({label})", src.locate(*span)))
            .collect();
        let inner = e.as_inner();
        let mut message = inner.to_string();
        let mut source = std::error::Error::source(inner);
        while let Some(s) = source {
            write!(message, ": {s}").expect("write to String");
            source = s.source();
        }
        format!("{}: {message} [variant {variant}]", at.join("; "))
    })?;
    // No ADJUST_COORDINATE_SPACE (naga's default flips gl_Position.y for wgpu): the renderer
    // does its own, exact GL -> Vulkan clip-space correction.
    let spv_options = naga::back::spv::Options {
        lang_version: (1, 3),
        flags: naga::back::spv::WriterFlags::LABEL_VARYINGS,
        ..Default::default()
    };
    let pipeline = naga::back::spv::PipelineOptions {
        shader_stage: stage,
        entry_point: "main".into(),
    };
    naga::back::spv::write_vec(&module, &info, &spv_options, Some(&pipeline))
        .map_err(|e| format!("SPIR-V output: {e} [variant {variant}]"))
}

/// Fails the build with the first few errors (the same mistake fails every variant that
/// compiles it).
fn fail_on(errors: &mut Vec<String>) {
    if errors.is_empty() {
        return;
    }
    errors.truncate(8);
    for e in errors.iter() {
        println!("cargo::error={e}");
    }
    panic!("shader compilation failed:\n{}", errors.join("\n"));
}

fn main() {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"));
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("OUT_DIR"));
    let shader_dir = root.join("shaders");
    let include_dir = shader_dir.join("include");
    println!("cargo::rerun-if-changed=shaders");
    println!("cargo::rerun-if-changed=src/raster/variant_flags.rs");

    let stages = [
        ("vert", naga::ShaderStage::Vertex),
        ("frag", naga::ShaderStage::Fragment),
    ];
    let sources: Vec<Spliced> = stages
        .iter()
        .map(|(ext, _)| splice(&shader_dir.join(format!("local.{ext}")), &include_dir))
        .collect();

    let spv_dir = out.join("shaders");
    std::fs::create_dir_all(&spv_dir).expect("create OUT_DIR/shaders");
    // Identical SPIR-V (e.g. a Phong vertex stage, which ignores the lighting flags) is stored once.
    let mut blobs: HashMap<Vec<u32>, String> = HashMap::new();
    let mut table = String::from(
        "// Generated by build.rs: (variant name, vertex SPIR-V, fragment SPIR-V).\n\
         pub static SHADERS: &[(&str, &[u8], &[u8])] = &[\n",
    );
    // Every valid variant with its defines, in a fixed order (the blob numbering follows it).
    let mut variants: Vec<(String, Vec<&str>)> = Vec::new();
    for (mode, mode_define) in MODES.iter().enumerate() {
        for flags in 0..(1u32 << FLAGS.len()) {
            if !variant_is_valid(mode, flags) {
                continue;
            }
            let mut defines = vec![*mode_define];
            defines.extend(
                FLAGS
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| flags & (1 << i) != 0)
                    .map(|(_, f)| *f),
            );
            variants.push((variant_name(mode, flags), defines));
        }
    }
    // naga compiles one variant at a time; spread the ~3,900 of them over the cores.
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let chunk = variants.len().div_ceil(threads).max(1);
    let compiled: Vec<Vec<Result<Vec<u32>, String>>> = std::thread::scope(|scope| {
        let workers: Vec<_> = variants
            .chunks(chunk)
            .map(|part| {
                let (stages, sources) = (&stages, &sources);
                scope.spawn(move || {
                    part.iter()
                        .flat_map(|(name, defines)| {
                            stages
                                .iter()
                                .zip(sources)
                                .map(move |((_, stage), src)| compile(src, *stage, defines, name))
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        workers
            .into_iter()
            .map(|w| w.join().expect("shader compile thread"))
            .collect()
    });
    let mut errors = Vec::new();
    let mut results = compiled.into_iter().flatten();
    for (name, _) in &variants {
        let mut files = Vec::new();
        for (ext, _) in &stages {
            match results.next().expect("one result per stage") {
                Ok(words) => {
                    let next = blobs.len();
                    let file = blobs
                        .entry(words)
                        .or_insert_with_key(|words| {
                            let file = format!("{next}.{ext}.spv");
                            let bytes: Vec<u8> =
                                words.iter().flat_map(|w| w.to_le_bytes()).collect();
                            std::fs::write(spv_dir.join(&file), bytes).expect("write SPIR-V");
                            file
                        })
                        .clone();
                    files.push(file);
                }
                Err(e) => errors.push(e),
            }
        }
        if let [vert, frag] = files.as_slice() {
            writeln!(
                table,
                "    (\"{name}\", include_bytes!(concat!(env!(\"OUT_DIR\"), \"/shaders/{vert}\")), \
                 include_bytes!(concat!(env!(\"OUT_DIR\"), \"/shaders/{frag}\"))),"
            )
            .expect("write to String");
        }
    }
    fail_on(&mut errors);
    table.push_str("];\n");
    // The compute pass of each PRELIT variant (few: Gouraud's lighting flags alone).
    let comp = splice(&shader_dir.join("light_vertices.comp"), &include_dir);
    table.push_str(
        "// Generated by build.rs: (PRELIT variant name, compute SPIR-V).\n\
         pub static COMPUTE_SHADERS: &[(&str, &[u8])] = &[\n",
    );
    for (name, defines) in variants.iter().filter(|(_, d)| d.contains(&"PRELIT")) {
        match compile(&comp, naga::ShaderStage::Compute, defines, name) {
            Ok(words) => {
                let file = format!("{name}.comp.spv");
                let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
                std::fs::write(spv_dir.join(&file), bytes).expect("write SPIR-V");
                writeln!(
                    table,
                    "    (\"{name}\", include_bytes!(concat!(env!(\"OUT_DIR\"), \"/shaders/{file}\"))),"
                )
                .expect("write to String");
            }
            Err(e) => errors.push(e),
        }
    }
    table.push_str("];\n");
    fail_on(&mut errors);
    std::fs::write(out.join("shader_table.rs"), table).expect("write shader_table.rs");
}
