//! What one frame of the window does: the local image drawn on the GPU when the state
//! changed, then one of two ways to the window.
//!
//! * **On the GPU** (the local view, clamped, with the identity display transform — exposure
//!   0, clamp, linear — on a device that blits the renderer's colour format into the
//!   swapchain's): the
//!   presenter blits the renderer's image into the swapchain image, and only the legend's
//!   band is read back, darkened and written over on the CPU and copied on top. No read back
//!   of the frame, no CPU quantisation; the bytes are those of the CPU path (the GPU rounds
//!   to nearest as the PNG writer does; tests/view.rs compares a capture with the composed
//!   frame).
//! * **On the CPU** (every other view, HDR, or an exposure or tone map): the local image is read
//!   back, the view composed with the path tracer's image, display-transformed and quantised
//!   as a PNG, the legend drawn over it, and the frame copied into the swapchain.
//!
//! Either way egui's panel is drawn over it on the GPU.

use std::time::Instant;

use super::{App, raster_options, write_rgba8_png};
use crate::image::{DisplayTransform, Encoding, Tonemap};
use crate::raster::{Frame, Patch};
use crate::view::composite::{self, ViewPicture};
use crate::view::panel::Panel;
use crate::view::{ViewError, ViewMode};

impl App {
    /// Draws the local image (on the GPU) when the state changed since the last one.
    pub(super) fn render_local(&mut self) -> Result<(), ViewError> {
        if self.local_generation == self.state.generation && self.gpu.is_some() {
            return Ok(());
        }
        if self.renderer.options().clamp == self.state.hdr {
            self.gpu = None;
            let opts = raster_options(&self.opts, self.state.hdr);
            self.renderer = self.renderer.with_options(&opts)?;
        }
        self.gpu = None;
        self.local = None;
        let t = Instant::now();
        let gpu = self.renderer.upload(&self.state.scene)?;
        let uploaded = t.elapsed();
        self.renderer.draw_on_gpu(&gpu)?;
        log::debug!(
            "view: local: upload {:.1} ms, draw {:.1} ms",
            uploaded.as_secs_f64() * 1e3,
            (t.elapsed() - uploaded).as_secs_f64() * 1e3
        );
        self.gpu = Some(gpu);
        self.local_generation = self.state.generation;
        Ok(())
    }

    /// Reads the local image back to the host, once per state drawn.
    pub(super) fn read_local(&mut self) -> Result<(), ViewError> {
        self.render_local()?;
        if self.local.is_none() {
            let gpu = self.gpu.as_ref().expect("drawn above");
            self.renderer.copy_back()?;
            self.local = Some(self.renderer.read_back(gpu)?);
        }
        Ok(())
    }

    /// The current view's picture, once [`App::read_local`] brought the local image back.
    pub(super) fn picture(&self) -> Option<ViewPicture<'_>> {
        let local = self.local.as_ref()?;
        let global = self.current_global().map(|g| &g.rendered.color);
        Some(composite::view_picture(
            self.state.view,
            self.state.split,
            &local.color,
            global,
        ))
    }

    /// The window's frame composed on the CPU: the picture, display-transformed, with the
    /// legend.
    pub(super) fn frame(&self, picture: &ViewPicture<'_>) -> Vec<u8> {
        let display = picture.png_options(&self.state).display();
        let mut frame = composite::to_rgba8(&picture.image, &display);
        let (w, h) = (picture.image.width, picture.image.height);
        let divider = (self.state.view == ViewMode::Split)
            .then(|| composite::split_column(self.state.split, w));
        let left = self.panel.as_ref().map_or(0, Panel::covered_width);
        let legend = self.legend(picture.note.as_deref());
        composite::draw_overlay(&mut frame, w, h, &legend, left, divider);
        frame
    }

    /// Whether this frame goes to the window on the GPU (see the module's documentation).
    fn shown_on_gpu(&self) -> bool {
        let identity = DisplayTransform {
            exposure: 0.0,
            tonemap: Tonemap::Clamp,
            encoding: Encoding::Linear,
        };
        // With HDR the colour is RGBA32F, whose values can lie within an ulp of a rounding
        // tie of the 8-bit conversion, where the GPU's rounding and the PNG writer's may
        // part (lavapipe differed by one on one pixel of 30 000 in tests/view_present.rs);
        // 16-bit UNORM values lie at least 1/514 of a step away from every tie.
        self.state.view == ViewMode::Local
            && !self.state.hdr
            && self.state.png_options().display() == identity
            && self
                .presenter
                .as_ref()
                .is_some_and(|p| p.can_show(&self.renderer))
    }

    /// The legend's band over the local image, composed on the CPU from that band alone:
    /// its first column, width, height and 8-bit RGBA pixels.
    fn legend_patch(&mut self) -> Result<(u32, u32, u32, Vec<u8>), ViewError> {
        let s = &self.state.scene.settings;
        let (w, h) = (s.width, s.height);
        let left = self.panel.as_ref().map_or(0, Panel::covered_width);
        let legend = self.legend(None);
        let (x, bw, bh) = composite::legend_band(&legend, w, h, left);
        let band = self.renderer.read_region(x, 0, bw, bh)?;
        let (bw, bh) = (band.width, band.height);
        let mut rgba = composite::to_rgba8(&band, &DisplayTransform::default());
        composite::draw_overlay(&mut rgba, bw, bh, &legend, 0, None);
        Ok((x, bw, bh, rgba))
    }

    pub(super) fn draw(&mut self) -> Result<(), ViewError> {
        let t0 = Instant::now();
        self.render_local()?;
        let t1 = Instant::now();
        let on_gpu = self.shown_on_gpu();
        let (x, width, height, rgba) = if on_gpu {
            self.legend_patch()?
        } else {
            self.read_local()?;
            let Some(picture) = self.picture() else {
                return Ok(());
            };
            let (w, h) = (picture.image.width, picture.image.height);
            (0, w, h, self.frame(&picture))
        };
        // The panel shows this state; its edits show in the next frame.
        let mut ui = match (&mut self.panel, &self.window) {
            (Some(panel), Some(window)) if panel.open => {
                let out = panel.run(window, &self.state);
                for edit in &out.edits {
                    // A refused edit is shown (state.edit_error) and changes nothing.
                    let _ = self.state.apply_edit(edit);
                }
                self.redraw |= out.repaint || !out.edits.is_empty();
                Some(out.frame)
            }
            _ => None,
        };
        let t2 = Instant::now();
        if let Some(p) = &mut self.presenter {
            let capture = self.capture.is_some();
            let frame = Frame {
                local: on_gpu.then_some(&self.renderer),
                patch: Some(Patch {
                    rgba: &rgba,
                    x,
                    y: 0,
                    width,
                    height,
                }),
            };
            let shown = p.present_with(&frame, ui.as_mut(), capture)?;
            if let (Some(file), Some(rgba)) = (self.capture.as_ref(), shown.filter(|_| capture)) {
                let (cw, ch) = p.extent();
                write_rgba8_png(file, &rgba, cw, ch)?;
                self.capture = None;
            }
        }
        log::debug!(
            "view: frame ({}): local {:.1} ms, compose {:.1} ms, present {:.1} ms",
            if on_gpu { "gpu" } else { "cpu" },
            (t1 - t0).as_secs_f64() * 1e3,
            (t2 - t1).as_secs_f64() * 1e3,
            t2.elapsed().as_secs_f64() * 1e3
        );
        self.frames += 1;
        if self.first_frame.is_none() {
            self.first_frame = Some(Instant::now());
        }
        Ok(())
    }
}
