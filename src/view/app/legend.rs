//! The legend at the window's top left: the view, the local settings, the lights, the display
//! transform, the path tracer's progress, the keys, and (in red) a refused edit or reload.

use super::App;
use crate::view::tracer::{GlobalImage, reduction_note};

impl App {
    /// The legend's lines and their colours; `note`: the picture's (difference scale, FLIP
    /// mean).
    pub(super) fn legend(&self, note: Option<&str>) -> Vec<(String, [u8; 3])> {
        let s = &self.state;
        let lm = &s.scene.light_model;
        let white = [230, 230, 230];
        let mut lines = vec![(
            format!(
                "view: {}   1 local 2 global 3 split 4 diff 5 FLIP",
                s.view.name()
            ),
            white,
        )];
        let lights: String = s
            .scene
            .lights
            .iter()
            .map(|l| if l.enabled { '+' } else { '-' })
            .collect();
        lines.push((
            format!(
                "local: {:?}, {:?}, {}, {} viewer, {}",
                s.scene.settings.shading,
                lm.specular_model,
                if lm.two_sided {
                    "two-sided"
                } else {
                    "one-sided"
                },
                if lm.local_viewer { "local" } else { "infinite" },
                if s.hdr { "hdr" } else { "clamped" },
            )
            .to_lowercase(),
            white,
        ));
        lines.push((
            format!(
                "lights [{lights}] picked {}  exposure {:+.1}  tone map {:?}",
                s.selected_light, s.exposure, s.tonemap
            )
            .to_lowercase(),
            white,
        ));
        let global = match (&self.global_error, self.current_global()) {
            (Some(e), _) => (format!("global: {e}"), [255, 120, 120]),
            (None, Some(g)) => (progress(g), white),
            (None, None) if s.view.needs_global() => ("global: tracing...".into(), white),
            (None, None) => ("global: off in the local view".into(), white),
        };
        lines.push(global);
        if let Some(note) = note {
            lines.push((note.to_owned(), white));
        }
        let grey = [180, 180, 180];
        for keys in [
            "drag orbit  shift/right-drag pan  wheel dolly",
            "F frame  R reset  F1-F8 lights  L pick, ctrl-drag move",
            "P shot  ctrl-S save  N edit panel  Q quit",
            "S shading  B blinn/phong  T two-sided  V viewer",
            "H hdr  E/W exposure  M tone map  [ ] shininess",
        ] {
            lines.push((keys.into(), grey));
        }
        if let Some(e) = &s.edit_error {
            lines.push((format!("edit refused: {e}"), [255, 120, 120]));
        }
        if let Some(e) = &s.reload_error {
            for (i, line) in e.lines().enumerate() {
                let prefix = if i == 0 {
                    "reload failed (last good scene kept): "
                } else {
                    "  "
                };
                lines.push((format!("{prefix}{line}"), [255, 120, 120]));
            }
        }
        lines
    }
}

/// The legend's line for the tracer's image: samples, the preview's resolution, error, time.
fn progress(g: &GlobalImage) -> String {
    format!(
        "global: {} spp{}, rel. error {:.1e}, {:.2} s",
        g.spp,
        reduction_note(g.reduction),
        g.rel_error,
        g.since_restart.as_secs_f64()
    )
}

#[cfg(test)]
mod tests {
    use std::time::{Duration, Instant};

    use glam::Vec4;

    use super::*;
    use crate::image::{Image, Rendered};

    fn image(reduction: u32) -> GlobalImage {
        GlobalImage {
            generation: 0,
            rendered: Rendered {
                color: Image::new(1, 1, Vec4::ONE),
                layers: Vec::new(),
            },
            spp: 1,
            full_resolution: reduction == 1,
            reduction,
            threads: 2,
            rel_error: 0.05,
            since_restart: Duration::from_millis(40),
            restarted: Instant::now(),
            bvh_builds: 1,
        }
    }

    #[test]
    fn the_legend_names_each_previews_resolution() {
        assert_eq!(
            progress(&image(8)),
            "global: 1 spp (1/8 res), rel. error 5.0e-2, 0.04 s"
        );
        assert_eq!(
            progress(&image(4)),
            "global: 1 spp (1/4 res), rel. error 5.0e-2, 0.04 s"
        );
        assert_eq!(
            progress(&image(1)),
            "global: 1 spp, rel. error 5.0e-2, 0.04 s"
        );
    }
}
