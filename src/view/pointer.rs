//! A script's pointer: winit window events made up for a script's `drag` and handed, one a
//! frame, to the window's own input path (the panel through egui-winit first, then the camera
//! and keys), so that a scripted run presses and drags the panel's widgets as a user would and
//! a panel that ignored its input would change nothing.

use std::collections::VecDeque;

use winit::dpi::PhysicalPosition;
use winit::event::{DeviceId, ElementState, MouseButton, WindowEvent};

/// Events waiting to be handed to the window, one a drawn frame.
#[derive(Debug, Default)]
pub struct ScriptedPointer {
    queue: VecDeque<WindowEvent>,
    /// The frame count when the last event was handed over: the next waits for a new frame.
    handed_at: Option<u64>,
}

impl ScriptedPointer {
    /// Queues a left-button drag: the pointer moves to `from` (window pixels), presses, moves
    /// by `by` in `steps` equal moves and releases.
    pub fn drag(&mut self, from: (f64, f64), by: (f64, f64), steps: u32) {
        let device_id = DeviceId::dummy();
        let at = |t: f64| WindowEvent::CursorMoved {
            device_id,
            position: PhysicalPosition::new(from.0 + t * by.0, from.1 + t * by.1),
        };
        let button = |state| WindowEvent::MouseInput {
            device_id,
            state,
            button: MouseButton::Left,
        };
        let steps = steps.max(1);
        self.queue.push_back(at(0.0));
        self.queue.push_back(button(ElementState::Pressed));
        for k in 1..=steps {
            self.queue.push_back(at(k as f64 / steps as f64));
        }
        self.queue.push_back(button(ElementState::Released));
    }

    /// The next event, if a frame was drawn since the last one (`frames`: frames drawn so far),
    /// so that each reaches egui in a frame of its own, as a user's moves do.
    pub fn next(&mut self, frames: u64) -> Option<WindowEvent> {
        if self.handed_at.is_some_and(|f| f >= frames) {
            return None;
        }
        let event = self.queue.pop_front()?;
        self.handed_at = Some(frames);
        Some(event)
    }

    /// Whether events are queued or the frame after the last one has not been drawn yet.
    pub fn busy(&self, frames: u64) -> bool {
        !self.queue.is_empty() || self.handed_at.is_some_and(|f| f >= frames)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_drag_presses_moves_in_steps_and_releases_one_event_a_frame() {
        let mut p = ScriptedPointer::default();
        p.drag((10.0, 20.0), (30.0, -6.0), 3);
        let mut events = vec![];
        let mut frame = 0;
        while p.busy(frame) {
            if let Some(e) = p.next(frame) {
                events.push(e);
                // Not again before the frame is drawn.
                assert!(p.next(frame).is_none());
            }
            frame += 1;
        }
        let moves: Vec<(f64, f64)> = events
            .iter()
            .filter_map(|e| match e {
                WindowEvent::CursorMoved { position, .. } => Some((position.x, position.y)),
                _ => None,
            })
            .collect();
        assert_eq!(
            moves,
            vec![(10.0, 20.0), (20.0, 18.0), (30.0, 16.0), (40.0, 14.0)]
        );
        let buttons: Vec<(usize, ElementState)> = events
            .iter()
            .enumerate()
            .filter_map(|(i, e)| match e {
                WindowEvent::MouseInput { state, button, .. } => {
                    assert_eq!(*button, MouseButton::Left);
                    Some((i, *state))
                }
                _ => None,
            })
            .collect();
        assert_eq!(
            buttons,
            vec![(1, ElementState::Pressed), (5, ElementState::Released)]
        );
    }
}
