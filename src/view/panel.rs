//! The editing panel (egui): every light and material field of the scene model, the light
//! model and the preset list, on the left of the window, toggled with `N`.
//!
//! The widgets show the current scene and turn each change into an [`Edit`], which the viewer
//! applies through [`ViewState::apply_edit`] as the script's `edit` event does: validated as
//! the loader validates, a refused value snaps back and the message shows at the panel's top
//! (and in the legend). egui-winit turns the window's events into egui's input; the painted
//! triangles go to the presenter ([`UiFrame`]), which draws them over the frame. Where each
//! field's widget was laid out is kept for a script's `drag`, which presses and drags it with
//! pointer events as a user would.

use std::collections::HashMap;
use std::time::Duration;

use egui::{Color32, ComboBox, DragValue, Rect, Response, Ui};
use glam::{Vec3, Vec4};
use toml::Value;
use winit::event::WindowEvent;
use winit::window::Window;

use super::edit::Edit;
use super::state::ViewState;
use crate::raster::UiFrame;
use crate::scene::{ColorControl, LightSpace, Material, SpecularModel, SpotFalloff, preset_names};

/// The panel's width in points.
pub const PANEL_WIDTH: f32 = 300.0;

/// egui's context and its winit input state.
pub struct Panel {
    ctx: egui::Context,
    input: egui_winit::State,
    pub open: bool,
    /// Each field's widget in the last frame (points), by field name (a colour's or a
    /// position's component `k` as `FIELD[k]`); `None` where it was scrolled out of view.
    widgets: HashMap<String, Option<Rect>>,
}

/// What one run of the panel produced.
pub struct PanelOutput {
    pub frame: UiFrame,
    pub edits: Vec<Edit>,
    /// egui wants another frame soon (an animation, a tooltip).
    pub repaint: bool,
}

impl Panel {
    /// The width in pixels the open panel covers at the window's left edge (0 when closed).
    pub fn covered_width(&self) -> u32 {
        if self.open {
            (PANEL_WIDTH * self.ctx.pixels_per_point()).ceil() as u32
        } else {
            0
        }
    }

    pub fn new(window: &Window) -> Panel {
        let ctx = egui::Context::default();
        let input = egui_winit::State::new(
            ctx.clone(),
            egui::ViewportId::ROOT,
            window,
            Some(window.scale_factor() as f32),
            None,
            None,
        );
        Panel {
            ctx,
            input,
            open: false,
            widgets: HashMap::new(),
        }
    }

    /// Where a pointer presses the widget of `field` (as a script's `edit` names fields, a
    /// component `k` of a colour or position as `FIELD[k]`): its centre in window pixels, as
    /// the last frame laid it out; `None` before the panel's first frame.
    pub fn widget_position(&self, field: &str) -> Result<Option<(f64, f64)>, String> {
        if !self.open {
            return Err("the panel is not open".into());
        }
        if self.widgets.is_empty() {
            return Ok(None);
        }
        match self.widgets.get(field) {
            Some(Some(rect)) => {
                let c = rect.center() * self.ctx.pixels_per_point();
                Ok(Some((c.x as f64, c.y as f64)))
            }
            Some(None) => Err(format!(
                "the widget of {field} is scrolled out of view (a taller window shows it)"
            )),
            None => Err(format!("the panel has no widget for {field}")),
        }
    }

    /// Passes a window event to egui; true when egui used it (the pointer is over the panel,
    /// a value is being typed), so that the viewer's own input should not see it.
    pub fn on_event(&mut self, window: &Window, event: &WindowEvent) -> bool {
        let response = self.input.on_window_event(window, event);
        self.open && (response.consumed || self.pointer_over_panel())
    }

    fn pointer_over_panel(&self) -> bool {
        self.ctx.is_pointer_over_egui()
    }

    /// Lays out the panel for `state` and paints it.
    pub fn run(&mut self, window: &Window, state: &ViewState) -> PanelOutput {
        let raw = self.input.take_egui_input(window);
        let mut edits = Vec::new();
        let widgets = &mut self.widgets;
        let output = self.ctx.run_ui(raw, |ui| {
            widgets.clear();
            let mut e = Edits {
                edits: &mut edits,
                widgets: &mut *widgets,
            };
            egui::Panel::left("illum-edit")
                .default_size(PANEL_WIDTH)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| panel_ui(ui, state, &mut e))
                });
        });
        self.input
            .handle_platform_output(window, output.platform_output);
        let repaint = output
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .is_some_and(|v| v.repaint_delay < Duration::from_millis(500));
        let pixels_per_point = output.pixels_per_point;
        PanelOutput {
            frame: UiFrame {
                primitives: self.ctx.tessellate(output.shapes, pixels_per_point),
                textures: output.textures_delta,
                pixels_per_point,
            },
            edits,
            repaint,
        }
    }
}

fn f64s(values: &[f32]) -> Value {
    Value::Array(values.iter().map(|&x| Value::Float(x as f64)).collect())
}

/// Collects the panel's edits, each a field path and its new value, and where each field's
/// widget is.
struct Edits<'a> {
    edits: &'a mut Vec<Edit>,
    widgets: &'a mut HashMap<String, Option<Rect>>,
}

impl Edits<'_> {
    fn push(&mut self, field: String, value: Value) {
        if let Ok(edit) = Edit::new(&field, value) {
            self.edits.push(edit);
        }
    }

    /// Notes where `field`'s widget is (`None` when its centre is out of view), and passes the
    /// response on.
    fn place(&mut self, ui: &Ui, field: String, r: Response) -> Response {
        let shown = ui.clip_rect().contains(r.rect.center());
        self.widgets.insert(field, shown.then_some(r.rect));
        r
    }

    fn values(&mut self, ui: &mut Ui, label: &str, field: String, values: &[f32], speed: f32) {
        let mut edited = values.to_vec();
        let mut changed = false;
        ui.horizontal(|ui| {
            ui.label(label);
            for (k, v) in edited.iter_mut().enumerate() {
                let r = ui.add(DragValue::new(v).speed(speed));
                changed |= self.place(ui, format!("{field}[{k}]"), r).changed();
            }
        });
        if changed {
            self.push(field, f64s(&edited));
        }
    }

    fn rgb(&mut self, ui: &mut Ui, label: &str, field: String, v: Vec3) {
        self.values(ui, label, field, &v.to_array(), 0.005);
    }

    fn number(&mut self, ui: &mut Ui, label: &str, field: String, v: f32, speed: f32) {
        let mut x = v;
        let changed = ui
            .horizontal(|ui| {
                ui.label(label);
                let r = ui.add(DragValue::new(&mut x).speed(speed));
                self.place(ui, field.clone(), r).changed()
            })
            .inner;
        if changed {
            self.push(field, Value::Float(x as f64));
        }
    }

    fn flag(&mut self, ui: &mut Ui, label: &str, field: String, v: bool) {
        let mut on = v;
        let r = ui.checkbox(&mut on, label);
        if self.place(ui, field.clone(), r).changed() {
            self.push(field, Value::Boolean(on));
        }
    }

    /// A choice among named values (as the scene format spells them).
    fn choice(&mut self, ui: &mut Ui, label: &str, field: String, current: &str, names: &[&str]) {
        let mut picked = None;
        ComboBox::from_label(label)
            .selected_text(current)
            .show_ui(ui, |ui| {
                for &name in names {
                    if ui.selectable_label(name == current, name).clicked() && name != current {
                        picked = Some(name);
                    }
                }
            });
        if let Some(name) = picked {
            self.push(field, Value::String(name.into()));
        }
    }
}

fn panel_ui(ui: &mut Ui, state: &ViewState, e: &mut Edits) {
    let scene = &state.scene;
    ui.heading("Edit (N hides)");
    if let Some(msg) = &state.edit_error {
        ui.colored_label(Color32::from_rgb(255, 120, 120), format!("refused: {msg}"));
    }
    egui::CollapsingHeader::new("Light model")
        .default_open(true)
        .show(ui, |ui| {
            let lm = &scene.light_model;
            e.rgb(ui, "ambient", "light_model.ambient".into(), lm.ambient);
            e.flag(
                ui,
                "local viewer",
                "light_model.local_viewer".into(),
                lm.local_viewer,
            );
            e.flag(
                ui,
                "two-sided",
                "light_model.two_sided".into(),
                lm.two_sided,
            );
            e.flag(ui, "lighting", "light_model.lighting".into(), lm.lighting);
            let specular = match lm.specular_model {
                SpecularModel::Blinn => "blinn",
                SpecularModel::Phong => "phong",
            };
            let names = ["blinn", "phong"];
            e.choice(
                ui,
                "specular",
                "light_model.specular_model".into(),
                specular,
                &names,
            );
            let control = match lm.color_control {
                ColorControl::SingleColor => "single-color",
                ColorControl::SeparateSpecularColor => "separate-specular-color",
            };
            let names = ["single-color", "separate-specular-color"];
            e.choice(
                ui,
                "colour control",
                "light_model.color_control".into(),
                control,
                &names,
            );
        });
    for (i, l) in scene.lights.iter().enumerate() {
        let title = match &l.name {
            Some(name) => format!("Light {i}: {name}"),
            None => format!("Light {i}"),
        };
        egui::CollapsingHeader::new(title)
            .default_open(i == 0)
            .show(ui, |ui| {
                let f = |key: &str| format!("lights[{i}].{key}");
                e.flag(ui, "enabled", f("enabled"), l.enabled);
                e.rgb(ui, "ambient", f("ambient"), l.ambient);
                e.rgb(ui, "diffuse", f("diffuse"), l.diffuse);
                e.rgb(ui, "specular", f("specular"), l.specular);
                let p: Vec4 = l.position;
                e.values(ui, "position", f("position"), &p.to_array(), 0.02);
                let space = match l.space {
                    LightSpace::World => "world",
                    LightSpace::Eye => "eye",
                };
                e.choice(ui, "space", f("space"), space, &["world", "eye"]);
                let a = l.attenuation;
                let abc = [a.constant, a.linear, a.quadratic];
                e.values(ui, "attenuation", f("attenuation"), &abc, 0.005);
                let d = l.spot.direction.to_array();
                e.values(ui, "spot direction", f("spot_direction"), &d, 0.01);
                e.number(ui, "spot cutoff", f("spot_cutoff"), l.spot.cutoff_deg, 0.5);
                let falloff = match l.spot.falloff {
                    SpotFalloff::Exponent => "opengl",
                    SpotFalloff::Smooth { .. } => "gltf",
                };
                e.choice(
                    ui,
                    "falloff",
                    f("spot_falloff"),
                    falloff,
                    &["opengl", "gltf"],
                );
                match l.spot.falloff {
                    SpotFalloff::Exponent => e.number(
                        ui,
                        "spot exponent",
                        f("spot_exponent"),
                        l.spot.exponent,
                        0.2,
                    ),
                    SpotFalloff::Smooth { inner_deg } => {
                        e.number(ui, "inner cutoff", f("spot_inner_cutoff"), inner_deg, 0.5)
                    }
                }
            });
    }
    let presets: Vec<&str> = preset_names().collect();
    for (i, o) in scene.objects.iter().enumerate() {
        egui::CollapsingHeader::new(format!("Object {i}: {}", o.name))
            .default_open(i == 0)
            .show(ui, |ui| {
                let (front, back) = (&o.material.front, &o.material.back);
                if front == back && !scene.light_model.two_sided {
                    material_ui(ui, e, &format!("objects[{i}].material"), front, &presets);
                } else {
                    ui.label("front");
                    material_ui(
                        ui,
                        e,
                        &format!("objects[{i}].material.front"),
                        front,
                        &presets,
                    );
                    ui.label("back");
                    material_ui(
                        ui,
                        e,
                        &format!("objects[{i}].material.back"),
                        back,
                        &presets,
                    );
                }
            });
    }
}

fn material_ui(ui: &mut Ui, e: &mut Edits, at: &str, m: &Material, presets: &[&str]) {
    let f = |key: &str| format!("{at}.{key}");
    e.choice(ui, "preset", f("preset"), "(pick to replace)", presets);
    e.rgb(ui, "ambient", f("ambient"), m.ambient);
    e.rgb(ui, "diffuse", f("diffuse"), m.diffuse);
    e.rgb(ui, "specular", f("specular"), m.specular);
    e.rgb(ui, "emission", f("emission"), m.emission);
    e.number(ui, "shininess", f("shininess"), m.shininess, 0.5);
    e.number(ui, "alpha", f("alpha"), m.alpha, 0.01);
    if let Some(mr) = &m.metal_roughness {
        ui.label("metal_roughness (the path tracer renders this)");
        e.rgb(
            ui,
            "base colour",
            f("metal_roughness.base_color"),
            mr.base_color,
        );
        e.number(
            ui,
            "metallic",
            f("metal_roughness.metallic"),
            mr.metallic,
            0.01,
        );
        e.number(
            ui,
            "roughness",
            f("metal_roughness.roughness"),
            mr.roughness,
            0.01,
        );
        e.number(
            ui,
            "specular",
            f("metal_roughness.specular"),
            mr.specular,
            0.01,
        );
    }
}
