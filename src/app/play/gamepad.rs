//! Gamepads (gilrs): the first connected pad's left stick walks the person (heading and speed,
//! with a dead zone: [`super::input::stick_velocity`]), its South button (A / Cross) runs. A
//! pad plugged in while the window runs is picked up; no pad, or no gamepad support on the
//! machine, is not an error.

use gilrs::{Axis, Button, Gilrs};

/// The machine's gamepads, when gamepad support could be opened.
pub struct Pads {
    gilrs: Option<Gilrs>,
}

impl std::fmt::Debug for Pads {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Pads")
            .field("open", &self.gilrs.is_some())
            .finish()
    }
}

impl Pads {
    /// Opens gamepad support; without it (no udev, say) the window runs on the keyboard alone
    /// and the reason is logged.
    pub fn open() -> Pads {
        let gilrs = match Gilrs::new() {
            Ok(g) => Some(g),
            Err(gilrs::Error::NotImplemented(g)) => {
                tracing::info!("gamepads are not supported here: keyboard only");
                Some(g)
            }
            Err(e) => {
                tracing::info!(error = %e, "no gamepad support: keyboard only");
                None
            }
        };
        Pads { gilrs }
    }

    /// The first connected pad's left stick `(x right, y up)` and run button, after taking in
    /// the events since the last call (connections included); `None` without a pad.
    pub fn poll(&mut self) -> Option<(f64, f64, bool)> {
        let g = self.gilrs.as_mut()?;
        while g.next_event().is_some() {}
        let (_, pad) = g.gamepads().find(|(_, p)| p.is_connected())?;
        Some((
            f64::from(pad.value(Axis::LeftStickX)),
            f64::from(pad.value(Axis::LeftStickY)),
            pad.is_pressed(Button::South),
        ))
    }
}
