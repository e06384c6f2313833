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
//! * **The global view** draws and reads back no local image (its size is the scene's, which
//!   the window sets): the tracer's image is display-transformed and quantised at its own
//!   size and replicated to the window's (a 160×90 preview is quantised once, not as 1280×720
//!   pixels; the bytes are those of the scaled image quantised), then the legend as above.
//!
//! Either way egui's panel is drawn over it on the GPU.
//!
//! On the GPU path a new local image is submitted with the legend band's copy and not waited
//! for: the panel's CPU work runs while the device draws, then the band is read, and the
//! presenter's blit follows the draw on the device's queue (see docs/viewer.md).

use std::time::Instant;

use winit::window::Window;

use super::{App, raster_options, write_rgba8_png};
use crate::image::{DisplayTransform, Encoding, Image, Tonemap};
use crate::raster::{Frame, Patch, Region, UiFrame};
use crate::view::composite::{self, ViewPicture};
use crate::view::panel::Panel;
use crate::view::state::ViewState;
use crate::view::{ViewError, ViewMode};

impl App {
    /// Uploads the state's scene when it changed since the last local image (with a renderer
    /// for the state's HDR setting); returns whether a new image is to be drawn.
    fn upload_if_changed(&mut self) -> Result<bool, ViewError> {
        if self.local_generation == self.state.generation && self.gpu.is_some() {
            return Ok(false);
        }
        if self.renderer.options().clamp == self.state.hdr {
            self.gpu = None;
            let opts = raster_options(&self.opts, self.state.hdr);
            self.renderer = self.renderer.with_options(&opts)?;
        }
        self.gpu = None;
        self.local = None;
        let t = Instant::now();
        self.gpu = Some(self.renderer.upload(&self.state.scene)?);
        log::debug!(
            "view: local: upload {:.1} ms",
            t.elapsed().as_secs_f64() * 1e3
        );
        Ok(true)
    }

    /// Reads the local image back to the host, once per state drawn (drawing it first, and
    /// copying it back in the same submission, when the state changed).
    pub(super) fn read_local(&mut self) -> Result<(), ViewError> {
        if self.upload_if_changed()? {
            let t = Instant::now();
            let gpu = self.gpu.as_ref().expect("uploaded above");
            self.renderer.draw(gpu)?;
            self.local_generation = self.state.generation;
            log::debug!(
                "view: local: draw + copy back {:.1} ms",
                t.elapsed().as_secs_f64() * 1e3
            );
        }
        if self.local.is_none() {
            let gpu = self.gpu.as_ref().expect("drawn above");
            self.renderer.copy_back()?;
            self.local = Some(self.renderer.read_back(gpu)?);
        }
        Ok(())
    }

    /// Whether the current view shows the local image (every view but the global one).
    fn shows_local(&self) -> bool {
        self.state.view != ViewMode::Global
    }

    /// [`App::read_local`] where the current view shows the local image.
    pub(super) fn read_local_if_shown(&mut self) -> Result<(), ViewError> {
        if self.shows_local() {
            self.read_local()?;
        }
        Ok(())
    }

    /// The current view's picture, once [`App::read_local_if_shown`] brought the local image
    /// back where the view shows it.
    pub(super) fn picture(&self) -> Option<ViewPicture<'_>> {
        let global = self.current_global().map(|g| &g.rendered.color);
        if !self.shows_local() {
            let s = &self.state.scene.settings;
            return Some(composite::global_picture(global, s.width, s.height));
        }
        let local = self.local.as_ref()?;
        Some(composite::view_picture(
            self.state.view,
            self.state.split,
            &local.color,
            global,
        ))
    }

    /// The window's frame composed on the CPU: the picture, display-transformed, with the
    /// legend; 8-bit RGBA and its width and height. The global view's is quantised at the
    /// tracer's size and replicated (see the module's documentation).
    pub(super) fn frame(&mut self) -> Result<(Vec<u8>, u32, u32), ViewError> {
        self.read_local_if_shown()?;
        let (mut frame, w, h, note) = if self.shows_local() {
            let picture = self.picture().expect("read back above");
            let display = picture.png_options(&self.state).display();
            let (w, h) = (picture.image.width, picture.image.height);
            (
                composite::to_rgba8(&picture.image, &display),
                w,
                h,
                picture.note,
            )
        } else {
            let s = &self.state.scene.settings;
            let (w, h) = (s.width, s.height);
            let black = composite::black(1, 1);
            let global = self.current_global().map_or(&black, |g| &g.rendered.color);
            let display = self.state.png_options().display();
            let frame = composite::to_rgba8_scaled(global, &display, w, h);
            (frame, w, h, None)
        };
        let divider = (self.state.view == ViewMode::Split)
            .then(|| composite::split_column(self.state.split, w));
        let left = self.panel.as_ref().map_or(0, Panel::covered_width);
        let legend = self.legend(note.as_deref());
        composite::draw_overlay(&mut frame, w, h, &legend, left, divider);
        Ok((frame, w, h))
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

    /// The legend's band over the local image (whose colour `band` is), composed on the CPU
    /// from that band alone as [`App::frame`] composes it: 8-bit RGBA pixels.
    fn band_patch(band: &Image, legend: &[(String, [u8; 3])]) -> Vec<u8> {
        let mut rgba = composite::to_rgba8(band, &DisplayTransform::default());
        composite::draw_overlay(&mut rgba, band.width, band.height, legend, 0, None);
        rgba
    }

    /// The panel's frame for this state when it is open; its edits apply to the state (and
    /// show in the next frame). Fields, not `&mut self`: it runs while the renderer is
    /// borrowed by a frame in flight.
    fn run_panel(
        panel: &mut Option<Panel>,
        window: Option<&Window>,
        state: &mut ViewState,
        redraw: &mut bool,
    ) -> Option<UiFrame> {
        match (panel, window) {
            (Some(panel), Some(window)) if panel.open => {
                let out = panel.run(window, state);
                for edit in &out.edits {
                    // A refused edit is shown (state.edit_error) and changes nothing.
                    let _ = state.apply_edit(edit);
                }
                *redraw |= out.repaint || !out.edits.is_empty();
                Some(out.frame)
            }
            _ => None,
        }
    }

    pub(super) fn draw(&mut self) -> Result<(), ViewError> {
        let t0 = Instant::now();
        // The generation this frame shows (the panel's edits below move it on).
        let shown = self.state.generation;
        let fresh = self.shows_local() && self.upload_if_changed()?;
        let on_gpu = self.shown_on_gpu();
        let window = self.window.clone();
        let (x, width, height, rgba, mut ui, t1);
        if on_gpu {
            let s = &self.state.scene.settings;
            let left = self.panel.as_ref().map_or(0, Panel::covered_width);
            let legend = self.legend(None);
            let (bx, bw, bh) = composite::legend_band(&legend, s.width, s.height, left);
            let band = if fresh {
                // The panel's edits below move the generation on: this frame shows the one
                // before them.
                let generation = self.state.generation;
                let gpu = self.gpu.as_ref().expect("uploaded above");
                let region = Region {
                    x: bx,
                    y: 0,
                    width: bw,
                    height: bh,
                };
                let in_flight = self.renderer.submit_on_gpu(gpu, Some(region))?;
                // The panel's CPU work while the device draws.
                ui = Self::run_panel(
                    &mut self.panel,
                    window.as_deref(),
                    &mut self.state,
                    &mut self.redraw,
                );
                let band = in_flight.finish()?;
                self.local_generation = generation;
                band.unwrap_or(Image {
                    width: 0,
                    height: 0,
                    pixels: Vec::new(),
                })
            } else {
                ui = None;
                self.renderer.read_region(bx, 0, bw, bh)?
            };
            t1 = Instant::now();
            (x, width, height) = (bx, band.width, band.height);
            rgba = Self::band_patch(&band, &legend);
            if !fresh {
                ui = Self::run_panel(
                    &mut self.panel,
                    window.as_deref(),
                    &mut self.state,
                    &mut self.redraw,
                );
            }
        } else {
            self.read_local_if_shown()?;
            t1 = Instant::now();
            x = 0;
            (rgba, width, height) = self.frame()?;
            ui = Self::run_panel(
                &mut self.panel,
                window.as_deref(),
                &mut self.state,
                &mut self.redraw,
            );
        }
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
        self.shown_generation = shown;
        self.frames += 1;
        if self.first_frame.is_none() {
            self.first_frame = Some(Instant::now());
        }
        Ok(())
    }
}
