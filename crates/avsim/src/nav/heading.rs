//! The agent's four grid headings and its four actions (SoundSpaces 1.0 semantics).

use crate::error::{Error, Result};
use crate::math::Vec3;

/// One of the four grid-aligned headings. Heading `h` has yaw `90·h` degrees: 0 faces −z,
/// 1 faces −x, 2 faces +z, 3 faces +x. A left turn adds one (mod 4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Heading(u8);

impl Heading {
    /// The four headings in index order.
    pub const ALL: [Heading; 4] = [Heading(0), Heading(1), Heading(2), Heading(3)];

    /// Heading with index `index` in `0..4`.
    pub fn new(index: u8) -> Result<Heading> {
        if index < 4 {
            Ok(Heading(index))
        } else {
            Err(Error::invalid("heading", index, "expected 0, 1, 2 or 3 (yaw 0, 90, 180, 270 degrees)"))
        }
    }

    /// Heading index in `0..4`.
    pub fn index(self) -> usize {
        self.0 as usize
    }

    /// The heading nearest to `yaw_deg` degrees (any real value; wraps modulo 360).
    pub fn from_yaw_deg(yaw_deg: f32) -> Result<Heading> {
        if !yaw_deg.is_finite() {
            return Err(Error::invalid("yaw", yaw_deg, "yaw must be a finite number of degrees"));
        }
        let quarter = (yaw_deg as f64 / 90.0).round().rem_euclid(4.0);
        Ok(Heading(quarter as u8 % 4))
    }

    /// Yaw in degrees: 0, 90, 180 or 270.
    pub fn yaw_deg(self) -> f32 {
        90.0 * self.0 as f32
    }

    /// Unit vector the agent faces (y = 0).
    pub fn forward(self) -> Vec3 {
        match self.0 {
            0 => Vec3::NEG_Z,
            1 => Vec3::NEG_X,
            2 => Vec3::Z,
            _ => Vec3::X,
        }
    }

    /// Grid step `(di, dj)` along x and z of one move forward.
    pub fn grid_step(self) -> [i32; 2] {
        match self.0 {
            0 => [0, -1],
            1 => [-1, 0],
            2 => [0, 1],
            _ => [1, 0],
        }
    }

    /// Heading after a 90° left turn.
    pub fn turn_left(self) -> Heading {
        Heading((self.0 + 1) % 4)
    }

    /// Heading after a 90° right turn.
    pub fn turn_right(self) -> Heading {
        Heading((self.0 + 3) % 4)
    }

    /// The opposite heading.
    pub fn reverse(self) -> Heading {
        Heading((self.0 + 2) % 4)
    }
}

/// The agent's actions, numbered as in SoundSpaces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Action {
    /// End the episode (success if on the goal node).
    Stop = 0,
    /// Move to the grid neighbour in the facing direction (stay if there is none: a collision).
    MoveForward = 1,
    /// Turn 90° left (yaw + 90°).
    TurnLeft = 2,
    /// Turn 90° right (yaw − 90°).
    TurnRight = 3,
}

impl Action {
    /// The four actions in number order.
    pub const ALL: [Action; 4] = [Action::Stop, Action::MoveForward, Action::TurnLeft, Action::TurnRight];

    /// SoundSpaces' name of the action: `STOP`, `MOVE_FORWARD`, `TURN_LEFT`, `TURN_RIGHT`.
    pub fn name(self) -> &'static str {
        match self {
            Action::Stop => "STOP",
            Action::MoveForward => "MOVE_FORWARD",
            Action::TurnLeft => "TURN_LEFT",
            Action::TurnRight => "TURN_RIGHT",
        }
    }

    /// The valid numbers with their names, for error messages: `0 STOP, 1 MOVE_FORWARD, …`.
    pub fn numbering() -> String {
        Action::ALL.iter().map(|a| format!("{} {}", *a as u8, a.name())).collect::<Vec<_>>().join(", ")
    }
}

impl TryFrom<i64> for Action {
    type Error = Error;
    fn try_from(value: i64) -> Result<Action> {
        Action::ALL
            .into_iter()
            .find(|&a| a as i64 == value)
            .ok_or_else(|| Error::invalid("action", value, format!("expected one of {}", Action::numbering())))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yaw_and_forward_follow_the_design_convention() {
        // yaw 0 faces −z, +90 faces −x: forward = (−sin yaw, 0, −cos yaw).
        for h in Heading::ALL {
            let yaw = h.yaw_deg().to_radians();
            let expected = Vec3::new(-yaw.sin(), 0.0, -yaw.cos());
            assert!((h.forward() - expected).length() < 1e-6, "{h:?}");
            let [di, dj] = h.grid_step();
            assert_eq!((di as f32, dj as f32), (h.forward().x, h.forward().z));
            assert_eq!(h.turn_left().turn_right(), h);
            assert_eq!(h.turn_left().turn_left(), h.reverse());
        }
    }

    #[test]
    fn from_yaw_rounds_and_wraps() {
        assert_eq!(Heading::from_yaw_deg(44.0).unwrap(), Heading(0));
        assert_eq!(Heading::from_yaw_deg(46.0).unwrap(), Heading(1));
        assert_eq!(Heading::from_yaw_deg(-90.0).unwrap(), Heading(3));
        assert_eq!(Heading::from_yaw_deg(720.0 + 180.0).unwrap(), Heading(2));
        assert!(Heading::from_yaw_deg(f32::NAN).unwrap_err().to_string().contains("yaw"));
        assert!(Heading::new(4).is_err());
    }

    #[test]
    fn actions_convert_from_integers() {
        for a in Action::ALL {
            assert_eq!(Action::try_from(a as i64).unwrap(), a);
        }
        let e = Action::try_from(7).unwrap_err().to_string();
        assert!(e.contains("action") && e.contains('7'), "{e}");
    }
}
