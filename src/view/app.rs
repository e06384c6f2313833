//! The viewer's event loop: window, presenter, local renderer, tracer, watcher and script.
//! What one frame does is in app/frame.rs, the legend in app/legend.rs, screenshots and other
//! files in app/output.rs.
//!
//! A frame is drawn when something changed (input, a new tracer image, a reload, a script
//! step); the local image is re-rendered whenever the state's generation moved. Idle, the loop
//! wakes every [`IDLE_POLL`] to look for tracer images and file changes.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use winit::window::{Window, WindowId};

use super::input::Input;
use super::panel::Panel;
use super::pointer::ScriptedPointer;
use super::reload::SceneWatcher;
use super::script::{self, Event};
use super::state::ViewState;
use super::tracer::{GlobalImage, Tracer, preview_hold, reduction_note};
use super::{ViewError, ViewMode, ViewOptions, display_available};
use crate::image::Rendered;
use crate::raster::{GpuScene, Presenter, RasterOptions, Renderer};
use crate::scene;

mod frame;
mod legend;
mod output;

pub(super) use output::next_free_name;
use output::write_rgba8_png;

const IDLE_POLL: Duration = Duration::from_millis(30);
/// How soon a script that waits (for the tracer, a reload) looks again: often enough to add
/// nothing noticeable, without spinning on a core the tracer needs.
const SCRIPT_POLL: Duration = Duration::from_millis(2);

/// Sent by the tracer's worker when an image is ready, so the window shows it at once
/// instead of at its next idle wake-up.
#[derive(Debug, Clone, Copy)]
struct TracerReady;

/// Opens the viewer and runs until the window closes or the script quits.
pub fn run(opts: ViewOptions) -> Result<(), ViewError> {
    if !display_available() {
        return Err(ViewError::NoDisplay);
    }
    let mut scene = match &opts.scene {
        Some(path) => scene::load_scene_with(path, &opts.overrides)?,
        None => scene::default_scene_with(&opts.overrides)?,
    };
    if let Some((w, h)) = opts.size {
        scene.settings.width = w;
        scene.settings.height = h;
    }
    let script = match &opts.script {
        Some(p) => script::load_script(p)?,
        None => Vec::new(),
    };
    let watcher = match &opts.scene {
        Some(p) => Some(SceneWatcher::new(p)?),
        None => None,
    };
    let event_loop = EventLoop::<TracerReady>::with_user_event()
        .build()
        .map_err(|e| ViewError::Window(e.to_string()))?;
    // The local renderer before the window, on a device that can also present to this
    // display: no Vulkan device fails here as `illum render` does.
    let display = event_loop
        .display_handle()
        .map_err(|e| ViewError::Window(e.to_string()))?
        .as_raw();
    let renderer = Renderer::for_window(&raster_options(&opts, false), display)?;
    let proxy = event_loop.create_proxy();
    let mut app = App {
        tracer: Tracer::new(opts.threads, move || {
            let _ = proxy.send_event(TracerReady);
        }),
        state: ViewState::new(scene),
        script: script.into_iter().enumerate().collect(),
        scripted: opts.script.is_some(),
        opts,
        watcher,
        renderer,
        window: None,
        panel: None,
        capture: None,
        presenter: None,
        gpu: None,
        local: None,
        local_generation: u64::MAX,
        shown_generation: u64::MAX,
        traced_generation: None,
        restarted: None,
        global_unshown: None,
        global: None,
        global_error: None,
        reloads: 0,
        wait: Wait::None,
        pointer: ScriptedPointer::default(),
        input: Input::default(),
        redraw: true,
        frames: 0,
        first_frame: None,
        error: None,
    };
    event_loop
        .run_app(&mut app)
        .map_err(|e| ViewError::Window(e.to_string()))?;
    if let Some(e) = app.error.take() {
        return Err(e);
    }
    if let Some(first) = app.first_frame {
        // From the end of the first frame (start-up and the first upload excluded).
        let seconds = first.elapsed().as_secs_f64();
        let frames = app.frames.saturating_sub(1);
        log::info!(
            "view: {frames} frames in {seconds:.3} s ({:.1} frames/s)",
            frames as f64 / seconds.max(1e-9)
        );
    }
    Ok(())
}

fn raster_options(opts: &ViewOptions, hdr: bool) -> RasterOptions {
    RasterOptions {
        device: opts.device.clone(),
        clamp: !hdr,
        validation: opts.validation,
        ..RasterOptions::default()
    }
}

/// What the script's head is waiting for.
enum Wait {
    None,
    Frames(u32),
    Reload { seen: u64, until: Instant },
}

pub(super) struct App {
    opts: ViewOptions,
    pub(super) state: ViewState,
    script: VecDeque<(usize, Event)>,
    scripted: bool,
    watcher: Option<SceneWatcher>,
    renderer: Renderer,
    tracer: Tracer,
    window: Option<Arc<Window>>,
    pub(super) panel: Option<Panel>,
    /// A script's `window_capture`: read back the next presented frame into this file.
    capture: Option<PathBuf>,
    presenter: Option<Presenter>,
    gpu: Option<GpuScene>,
    /// The local image on the host: read back only for screenshots and the views composed
    /// on the CPU (see app/frame.rs); `None` until then after each draw.
    local: Option<Rendered>,
    /// The state generation the renderer's last frame (on the GPU) shows.
    local_generation: u64,
    /// The state generation the window's last frame shows (the global view's draws no local
    /// image).
    shown_generation: u64,
    traced_generation: Option<u64>,
    /// When the tracer was last restarted.
    restarted: Option<Instant>,
    global: Option<GlobalImage>,
    /// A tracer image taken up but not yet drawn: its restart and reduction (for the log).
    global_unshown: Option<(Instant, u32)>,
    global_error: Option<String>,
    reloads: u64,
    wait: Wait,
    /// A script's `drag`, as window events still to come.
    pointer: ScriptedPointer,
    pub(super) input: Input,
    pub(super) redraw: bool,
    frames: u64,
    first_frame: Option<Instant>,
    error: Option<ViewError>,
}

impl App {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: ViewError) {
        if self.error.is_none() {
            self.error = Some(e);
        }
        event_loop.exit();
    }

    fn open_window(&mut self, event_loop: &ActiveEventLoop) -> Result<(), ViewError> {
        let s = &self.state.scene.settings;
        let title = format!("illum view: {}", self.state.scene.name);
        let attributes = Window::default_attributes()
            .with_title(title)
            .with_inner_size(PhysicalSize::new(s.width, s.height));
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .map_err(|e| ViewError::Window(e.to_string()))?,
        );
        let handle_error =
            |e: winit::raw_window_handle::HandleError| ViewError::Window(e.to_string());
        let display = window.display_handle().map_err(handle_error)?.as_raw();
        let raw = window.window_handle().map_err(handle_error)?.as_raw();
        let size = window.inner_size();
        let presenter = Presenter::new(&self.renderer, display, raw, size.width, size.height)?;
        log::info!("view: presenting on {}", presenter.device_name());
        self.state.set_size(size.width.max(1), size.height.max(1));
        self.presenter = Some(presenter);
        self.panel = Some(Panel::new(&window));
        self.window = Some(window);
        Ok(())
    }

    /// Reloads the scene when its files changed; a bad edit keeps the last good scene.
    fn check_reload(&mut self) {
        let (Some(watcher), Some(path)) = (&mut self.watcher, &self.opts.scene) else {
            return;
        };
        if !watcher.changed() {
            return;
        }
        self.reloads += 1;
        match scene::load_scene_with(path, &self.opts.overrides) {
            Ok(scene) => {
                log::info!("view: reloaded {}", path.display());
                self.state.replace_scene(scene);
            }
            Err(e) => {
                log::warn!("view: reload failed, keeping the last good scene: {e}");
                self.state.reload_error = Some(e.to_string());
            }
        }
        self.redraw = true;
    }

    fn update_global(&mut self) {
        let generation = self.state.generation;
        let wanted = self.state.view.needs_global() || self.script_waits_for_global();
        if wanted && self.traced_generation != Some(generation) {
            // The global view draws no local image beside the tracer (see app/frame.rs).
            let window_idle = self.state.view == ViewMode::Global;
            self.tracer
                .restart(&self.state.scene, generation, window_idle);
            self.traced_generation = Some(generation);
            self.restarted = Some(Instant::now());
            self.global_error = None;
        }
        if let Some(result) = self.tracer.poll() {
            match result {
                Ok(image) if image.generation == generation => {
                    // Traced by `since_restart`, taken up by the window now.
                    log::debug!(
                        "view: global {} spp{} {:.1} ms after the change (ready at {:.1} ms)",
                        image.spp,
                        reduction_note(image.reduction),
                        image.restarted.elapsed().as_secs_f64() * 1e3,
                        image.since_restart.as_secs_f64() * 1e3
                    );
                    self.global_unshown = Some((image.restarted, image.reduction));
                    self.global = Some(image);
                    self.redraw = true;
                }
                Ok(_) => {}
                Err(e) => {
                    self.global_error = Some(e);
                    self.redraw = true;
                }
            }
        }
    }

    /// Until when the frame showing a change waits for the tracer's preview of it (see
    /// [`preview_hold`]).
    fn held_for_preview(&self) -> Option<Instant> {
        let waiting = self.current_global().is_none()
            && self.global_error.is_none()
            && self.capture.is_none()
            && self.traced_generation == Some(self.state.generation);
        preview_hold(self.state.view == ViewMode::Global, waiting, self.restarted)
    }

    fn script_waits_for_global(&self) -> bool {
        self.script
            .front()
            .is_some_and(|(_, e)| matches!(e, Event::WaitGlobal { .. }))
    }

    /// The current global image, if it shows the current state.
    pub(super) fn current_global(&self) -> Option<&GlobalImage> {
        self.global
            .as_ref()
            .filter(|g| g.generation == self.state.generation)
    }

    /// Ctrl + `S`: the edited scene into `file`; the outcome goes to the log (stderr).
    pub(super) fn user_save(&mut self, file: &Path) {
        match self.save(file) {
            Ok(()) => log::warn!("view: saved the scene as {}", file.display()),
            Err(e) => log::error!("view: save: {e}"),
        }
    }

    pub(super) fn save(&self, file: &Path) -> Result<(), ViewError> {
        scene::save_scene(&self.state.edited_scene(), file)?;
        log::info!("view: saved {}", file.display());
        Ok(())
    }

    /// A window's input event (or a script's pointer event): to the open panel where it takes
    /// it, else to the camera and keys; true to quit.
    fn input_event(&mut self, event: &WindowEvent) -> bool {
        if let (Some(panel), Some(window)) = (&mut self.panel, &self.window)
            && panel.on_event(window, event)
        {
            self.redraw = true;
            return false;
        }
        super::input::window_input(self, event)
    }

    /// Carries out script events until one has to wait for a later frame; `Ok(true)` at quit.
    fn step_script(&mut self) -> Result<bool, ViewError> {
        if let Some(event) = self.pointer.next(self.frames) {
            self.input_event(&event);
            // The next event waits for this frame.
            self.redraw = true;
            return Ok(false);
        }
        if self.pointer.busy(self.frames) {
            return Ok(false);
        }
        while let Some((index, event)) = self.script.front().cloned() {
            let fail = |message: String| ViewError::ScriptStep {
                index: index + 1,
                event: format!("{event:?}"),
                message,
            };
            // Screenshots and waits see the state only once the frame shows it.
            let drawn = self.shown_generation == self.state.generation;
            if self.capture.is_some() {
                // A capture waits for its frame.
                return Ok(false);
            }
            match &event {
                Event::Panel { open } => {
                    if let Some(panel) = &mut self.panel {
                        panel.open = *open;
                    }
                    self.script.pop_front();
                    self.redraw = true;
                    return Ok(false);
                }
                Event::Drag {
                    widget,
                    dx,
                    dy,
                    steps,
                } => {
                    let panel = self.panel.as_ref().ok_or_else(|| fail("no panel".into()))?;
                    let Some(from) = panel.widget_position(widget).map_err(fail)? else {
                        return Ok(false); // until the panel's first frame
                    };
                    self.pointer.drag(from, (*dx, *dy), *steps);
                    self.script.pop_front();
                    return Ok(false);
                }
                Event::WindowCapture { file } => {
                    self.capture = Some(file.clone());
                    self.script.pop_front();
                    self.redraw = true;
                    return Ok(false);
                }
                Event::Screenshot { file } | Event::WindowShot { file } if !drawn => {
                    let _ = file;
                    return Ok(false);
                }
                Event::Screenshot { file } => self.screenshot(file)?,
                Event::WindowShot { file } => self.window_shot(file)?,
                Event::Save { file } => self.save(file)?,
                Event::WaitGlobal { spp } => {
                    if let Some(e) = &self.global_error {
                        return Err(fail(e.clone()));
                    }
                    let done = self
                        .current_global()
                        .is_some_and(|g| g.full_resolution && g.spp >= *spp);
                    if !done {
                        return Ok(false);
                    }
                }
                Event::WaitFrames { frames } => match self.wait {
                    Wait::Frames(0) => self.wait = Wait::None,
                    Wait::Frames(ref mut n) => {
                        *n -= 1;
                        return Ok(false);
                    }
                    _ => {
                        self.wait = Wait::Frames(*frames);
                        return Ok(false);
                    }
                },
                Event::WaitReload { timeout_s } => match self.wait {
                    Wait::Reload { seen, until } => {
                        if self.reloads > seen {
                            self.wait = Wait::None;
                        } else if Instant::now() > until {
                            return Err(fail(format!("no reload within {timeout_s} s")));
                        } else {
                            return Ok(false);
                        }
                    }
                    _ => {
                        self.wait = Wait::Reload {
                            seen: self.reloads,
                            until: Instant::now() + Duration::from_secs_f64(timeout_s.max(0.0)),
                        };
                        return Ok(false);
                    }
                },
                Event::Quit => return Ok(true),
                other => {
                    // One change a frame, as a user's input arrives.
                    super::input::apply_event(&mut self.state, other).map_err(fail)?;
                    self.script.pop_front();
                    self.redraw = true;
                    return Ok(false);
                }
            }
            self.script.pop_front();
            self.redraw = true;
        }
        Ok(false)
    }
}

impl ApplicationHandler<TracerReady> for App {
    /// The tracer's image is taken up now and its redraw asked for, so that it is drawn in
    /// this turn of the loop (redraws come after user events), not after `about_to_wait`.
    fn user_event(&mut self, _event_loop: &ActiveEventLoop, _event: TracerReady) {
        if self.window.is_none() {
            return;
        }
        self.update_global();
        if self.redraw
            && self.held_for_preview().is_none()
            && let Some(w) = &self.window
        {
            self.redraw = false;
            w.request_redraw();
        }
    }

    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_some() {
            return;
        }
        if let Err(e) = self.open_window(event_loop) {
            self.fail(event_loop, e);
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                if let Some(p) = &mut self.presenter {
                    p.resize(size.width, size.height);
                }
                self.state.set_size(size.width.max(1), size.height.max(1));
                self.redraw = true;
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.draw() {
                    self.fail(event_loop, e);
                } else if let Some((restarted, reduction)) = self.global_unshown.take() {
                    log::debug!(
                        "view: global image{} on screen {:.1} ms after the change",
                        reduction_note(reduction),
                        restarted.elapsed().as_secs_f64() * 1e3
                    );
                }
            }
            other => {
                if self.input_event(&other) {
                    event_loop.exit();
                }
            }
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_none() {
            return;
        }
        self.check_reload();
        self.update_global();
        if self.scripted {
            match self.step_script() {
                Ok(true) => {
                    event_loop.exit();
                    return;
                }
                Ok(false) => {}
                Err(e) => {
                    self.fail(event_loop, e);
                    return;
                }
            }
            if self.script.is_empty() {
                // A script without `quit` leaves the window open for the user.
                self.scripted = false;
            }
            // A scripted change restarts the tracer now, not a loop turn later.
            self.update_global();
        }
        let held = self.held_for_preview();
        let needs_frame = held.is_none()
            && (self.redraw
                || self.capture.is_some()
                || self.shown_generation != self.state.generation);
        if needs_frame {
            self.redraw = false;
            if let Some(w) = &self.window {
                w.request_redraw();
            }
        }
        event_loop.set_control_flow(if needs_frame {
            ControlFlow::Poll
        } else if let Some(until) = held {
            // The tracer's image wakes the loop before that.
            ControlFlow::WaitUntil(until)
        } else if self.scripted {
            ControlFlow::WaitUntil(Instant::now() + SCRIPT_POLL)
        } else {
            ControlFlow::WaitUntil(Instant::now() + IDLE_POLL)
        });
    }
}
