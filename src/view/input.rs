//! Keys, mouse and scripted events, turned into changes of the [`ViewState`].
//!
//! Mouse: left drag orbits (0.3° a pixel), shift + left or right drag pans, the wheel dollies;
//! in the split view a left drag that starts on the divider moves it. Keys: `1`–`5` the views,
//! `F` frame all, `R` reset, `S` shading, `B` Blinn / Phong, `T` two-sided, `V` local viewer,
//! `H` HDR, `E` / `W` exposure ±½ stop, `M` tone map, `[` / `]` shininess ÷ / × 1.25, `F1`–`F8`
//! toggle lights, `L` picks the next light and ctrl + left drag moves it, `P` screenshot,
//! ctrl + `S` saves the edited scene, `N` shows or hides the editing panel, `Q` / Escape quit.
//! Events the open panel uses (the pointer over it, typing into it) do not reach these.

use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::keyboard::{Key, ModifiersState, NamedKey};

use super::app::App;
use super::edit::Edit;
use super::script::Event;
use super::state::{ViewMode, ViewState};
use crate::image::Tonemap;
use crate::scene::{Shading, SpecularModel};

const DEGREES_PER_PIXEL: f32 = 0.3;

/// Pointer state between events.
#[derive(Debug, Default)]
pub struct Input {
    modifiers: ModifiersState,
    cursor: Option<(f64, f64)>,
    left: bool,
    right: bool,
    dragging_divider: bool,
}

/// Applies a scripted (or key-equivalent) state change.
pub fn apply_event(state: &mut ViewState, event: &Event) -> Result<(), String> {
    match *event {
        Event::Orbit { yaw_deg, pitch_deg } => state.orbit(yaw_deg, pitch_deg),
        Event::Pan { x, y } => state.pan(x, y),
        Event::Dolly { factor } => {
            if !(factor.is_finite() && factor > 0.0) {
                return Err(format!("factor {factor} is not a positive number"));
            }
            state.dolly(factor)
        }
        Event::FrameAll => state.frame_all(),
        Event::Reset => state.reset(),
        Event::Shininess { value, object } => state.set_shininess(object, value)?,
        Event::Edit {
            ref field,
            ref value,
            ref expect_error,
        } => {
            let result = Edit::new(field, value.clone()).and_then(|e| state.apply_edit(&e));
            match (result, expect_error) {
                (Ok(()), None) => {}
                (Err(e), None) => return Err(e),
                (Err(e), Some(want)) if e.contains(want.as_str()) => {}
                (Err(e), Some(want)) => {
                    return Err(format!("refused with `{e}`, not with `{want}`"));
                }
                (Ok(()), Some(want)) => {
                    return Err(format!(
                        "accepted, but a refusal with `{want}` was expected"
                    ));
                }
            }
        }
        Event::Light { index, enabled } => state.set_light(index, enabled)?,
        Event::MoveLight { index, x, y } => state.move_light(index, x, y)?,
        Event::View { view } => state.view = view,
        Event::Split { at } => state.split = at.clamp(0.0, 1.0),
        Event::Shading { shading } => state.set_shading(shading),
        Event::Specular { model } => state.set_specular(model),
        Event::TwoSided { on } => state.set_two_sided(on),
        Event::LocalViewer { on } => state.set_local_viewer(on),
        Event::Hdr { on } => state.set_hdr(on),
        Event::Exposure { stops } => {
            if !stops.is_finite() {
                return Err(format!("exposure {stops} is not finite"));
            }
            state.exposure = stops
        }
        Event::WaitGlobal { .. }
        | Event::WaitFrames { .. }
        | Event::WaitReload { .. }
        | Event::Screenshot { .. }
        | Event::WindowShot { .. }
        | Event::Save { .. }
        | Event::Panel { .. }
        | Event::WindowCapture { .. }
        | Event::Drag { .. }
        | Event::Quit => {}
    }
    Ok(())
}

fn key(state: &mut ViewState, key: &Key, modifiers: ModifiersState) -> Option<Event> {
    if modifiers.control_key()
        && let Key::Character(c) = key
        && c.eq_ignore_ascii_case("s")
    {
        return Some(Event::Save {
            file: super::app::next_free_name("toml"),
        });
    }
    match key {
        Key::Named(NamedKey::Escape) => return Some(Event::Quit),
        Key::Named(named) => {
            let n = match named {
                NamedKey::F1 => 0,
                NamedKey::F2 => 1,
                NamedKey::F3 => 2,
                NamedKey::F4 => 3,
                NamedKey::F5 => 4,
                NamedKey::F6 => 5,
                NamedKey::F7 => 6,
                NamedKey::F8 => 7,
                _ => return None,
            };
            let on = state.scene.lights.get(n).map(|l| !l.enabled)?;
            let _ = state.set_light(n, on);
        }
        Key::Character(c) => match c.to_lowercase().as_str() {
            "1" => state.view = ViewMode::Local,
            "2" => state.view = ViewMode::Global,
            "3" => state.view = ViewMode::Split,
            "4" => state.view = ViewMode::Difference,
            "5" => state.view = ViewMode::Flip,
            "f" => state.frame_all(),
            "r" => state.reset(),
            "s" => state.set_shading(match state.scene.settings.shading {
                Shading::Flat => Shading::Gouraud,
                Shading::Gouraud => Shading::Phong,
                Shading::Phong => Shading::Flat,
            }),
            "b" => state.set_specular(match state.scene.light_model.specular_model {
                SpecularModel::Blinn => SpecularModel::Phong,
                SpecularModel::Phong => SpecularModel::Blinn,
            }),
            "t" => state.set_two_sided(!state.scene.light_model.two_sided),
            "v" => state.set_local_viewer(!state.scene.light_model.local_viewer),
            "h" => state.set_hdr(!state.hdr),
            "e" => state.exposure += 0.5,
            "w" => state.exposure -= 0.5,
            "m" => {
                state.tonemap = match state.tonemap {
                    Tonemap::Clamp => Tonemap::Reinhard,
                    Tonemap::Reinhard => Tonemap::Aces,
                    Tonemap::Aces => Tonemap::Clamp,
                }
            }
            "[" | "]" => {
                let factor: f32 = if c.as_str() == "]" { 1.25 } else { 0.8 };
                let values: Vec<f32> = state
                    .scene
                    .objects
                    .iter()
                    .map(|o| o.material.front.shininess)
                    .collect();
                for (i, s) in values.into_iter().enumerate() {
                    let next = if s == 0.0 && factor > 1.0 {
                        1.0
                    } else {
                        s * factor
                    };
                    let _ = state.set_shininess(Some(i), next.min(10_000.0));
                }
            }
            "p" => {
                return Some(Event::Screenshot {
                    file: super::app::next_free_name("png"),
                });
            }
            "n" => return Some(Event::Panel { open: true }),
            "l" => {
                let n = state.scene.lights.len().max(1);
                state.selected_light = (state.selected_light + 1) % n;
            }
            "q" => return Some(Event::Quit),
            _ => {}
        },
        _ => {}
    }
    None
}

/// Handles keyboard and mouse input; true when the user asked to quit.
pub(super) fn window_input(app: &mut App, event: &WindowEvent) -> bool {
    let (w, h) = (
        app.state.scene.settings.width as f64,
        app.state.scene.settings.height as f64,
    );
    match event {
        WindowEvent::ModifiersChanged(m) => app.input.modifiers = m.state(),
        WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
            match key(&mut app.state, &event.logical_key, app.input.modifiers) {
                Some(Event::Quit) => return true,
                Some(Event::Screenshot { file }) => {
                    app.user_screenshot(&file);
                }
                Some(Event::Save { file }) => app.user_save(&file),
                Some(Event::Panel { .. }) => {
                    if let Some(panel) = &mut app.panel {
                        panel.open = !panel.open;
                    }
                }
                _ => {}
            }
            app.redraw = true;
        }
        WindowEvent::MouseInput { state, button, .. } => {
            let down = *state == ElementState::Pressed;
            match button {
                MouseButton::Left => {
                    app.input.left = down;
                    app.input.dragging_divider =
                        down && app.state.view == ViewMode::Split
                            && app.input.cursor.is_some_and(|(x, _)| {
                                (x - app.state.split as f64 * w).abs() <= 4.0
                            });
                }
                MouseButton::Right | MouseButton::Middle => app.input.right = down,
                _ => {}
            }
        }
        WindowEvent::CursorMoved { position, .. } => {
            let (x, y) = (position.x, position.y);
            if let Some((px, py)) = app.input.cursor {
                let (dx, dy) = ((x - px) as f32, (y - py) as f32);
                let pan = app.input.right || (app.input.left && app.input.modifiers.shift_key());
                let light = app.input.left && app.input.modifiers.control_key();
                if light {
                    let i = app.state.selected_light;
                    let _ =
                        app.state
                            .move_light(i, dx / h.max(1.0) as f32, -dy / h.max(1.0) as f32);
                } else if app.input.dragging_divider {
                    app.state.split = (x / w.max(1.0)).clamp(0.0, 1.0) as f32;
                    app.redraw = true;
                } else if pan {
                    app.state
                        .pan(dx / h.max(1.0) as f32, -dy / h.max(1.0) as f32);
                } else if app.input.left {
                    app.state
                        .orbit(-dx * DEGREES_PER_PIXEL, dy * DEGREES_PER_PIXEL);
                }
            }
            app.input.cursor = Some((x, y));
        }
        WindowEvent::MouseWheel { delta, .. } => {
            let lines = match delta {
                MouseScrollDelta::LineDelta(_, y) => *y,
                MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
            };
            app.state.dolly(0.9f32.powf(lines));
        }
        _ => {}
    }
    false
}
