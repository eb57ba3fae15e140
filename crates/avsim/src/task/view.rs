//! Views of an env for people (not for the agent): the first-person colour image at any size.

use super::env::Env;
use crate::error::{Error, Result};
use crate::render::{render, CameraSpec, Sensors};

/// RGB (H·W·3 bytes) seen from env's current pose, whatever its sensors, 90° HFOV.
pub fn first_person_rgb(env: &Env, width: u32, height: u32) -> Result<Vec<u8>> {
    let assets = env.assets().ok_or_else(|| Error::State("the env has not been reset".into()))?;
    let (node, heading) = env.pose();
    let camera = CameraSpec::new(width, height, 90.0)?;
    let frame = render(&assets.scene, assets.ear(node)?, heading.yaw_deg(), &camera, Sensors::RGB)?;
    frame.rgb.ok_or_else(|| Error::State("the renderer returned no colour".into()))
}
