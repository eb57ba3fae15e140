//! The pinhole camera: image size, field of view, and the ray through every pixel centre.
//!
//! Camera frame: looks along −z, x to the right, y up (the agent frame at yaw 0). Square pixels:
//! the vertical field of view follows from the horizontal one and the aspect ratio. Row 0 is the
//! top of the image.

use crate::error::{Error, Result};
use crate::math::Vec3;
use std::hash::{Hash, Hasher};
use std::sync::{Arc, OnceLock};

/// Largest accepted image edge, in pixels.
pub const MAX_IMAGE_SIZE: u32 = 4096;

/// Image size and horizontal field of view of a pinhole camera.
///
/// Equality and hashing use `(width, height, hfov_deg)` only, so a spec can key a frame cache.
/// The per-pixel ray directions are computed once, on first use, and shared by clones.
#[derive(Clone, Debug)]
pub struct CameraSpec {
    width: u32,
    height: u32,
    hfov_deg: f32,
    rays: Arc<OnceLock<CameraRays>>,
}

/// Per-pixel rays in the camera frame: unit direction and the z-depth per metre of ray length.
#[derive(Debug)]
pub(crate) struct CameraRays {
    /// `[x, y, z, cos]` per pixel, row-major: unit direction (z < 0) and `cos = −z`, the factor
    /// that turns a hit distance along the ray into z-depth along the optical axis.
    pub(crate) rays: Vec<[f32; 4]>,
}

impl CameraSpec {
    /// A camera of `width × height` pixels with horizontal field of view `hfov_deg` degrees.
    ///
    /// Errors name the bad value: sizes must be 1 to [`MAX_IMAGE_SIZE`] pixels, the field of
    /// view finite and strictly between 0 and 180 degrees.
    pub fn new(width: u32, height: u32, hfov_deg: f32) -> Result<CameraSpec> {
        for (name, v) in [("width", width), ("height", height)] {
            if v == 0 || v > MAX_IMAGE_SIZE {
                return Err(Error::invalid(name, v, format!("expected 1 to {MAX_IMAGE_SIZE} pixels")));
            }
        }
        if !(hfov_deg.is_finite() && hfov_deg > 0.0 && hfov_deg < 180.0) {
            return Err(Error::invalid("hfov", hfov_deg, "expected degrees strictly between 0 and 180"));
        }
        Ok(CameraSpec { width, height, hfov_deg, rays: Arc::new(OnceLock::new()) })
    }

    /// Like [`CameraSpec::new`] for wide user input (e.g. from Python): negative or huge sizes
    /// are reported with the value as given.
    pub fn from_user(width: i64, height: i64, hfov_deg: f64) -> Result<CameraSpec> {
        let pixels = |name: &'static str, v: i64| {
            u32::try_from(v)
                .ok()
                .filter(|&p| (1..=MAX_IMAGE_SIZE).contains(&p))
                .ok_or_else(|| Error::invalid(name, v, format!("expected 1 to {MAX_IMAGE_SIZE} pixels")))
        };
        CameraSpec::shared(pixels("width", width)?, pixels("height", height)?, hfov_deg as f32)
    }

    /// Like [`CameraSpec::new`], reusing a process-wide spec (and so its computed pixel rays) for
    /// the same parameters; up to 16 distinct specs are kept.
    pub fn shared(width: u32, height: u32, hfov_deg: f32) -> Result<CameraSpec> {
        static SPECS: parking_lot::Mutex<Vec<CameraSpec>> = parking_lot::Mutex::new(Vec::new());
        let spec = CameraSpec::new(width, height, hfov_deg)?;
        let mut specs = SPECS.lock();
        if let Some(found) = specs.iter().find(|s| **s == spec) {
            return Ok(found.clone());
        }
        if specs.len() >= 16 {
            specs.remove(0);
        }
        specs.push(spec.clone());
        Ok(spec)
    }

    /// Image width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Image height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Horizontal field of view in degrees.
    pub fn hfov_deg(&self) -> f32 {
        self.hfov_deg
    }

    /// Vertical field of view in degrees (square pixels).
    pub fn vfov_deg(&self) -> f32 {
        let tan_half = (self.hfov_deg.to_radians() * 0.5).tan() * self.height as f32 / self.width as f32;
        2.0 * tan_half.atan().to_degrees()
    }

    /// Number of pixels, `width × height`.
    pub fn num_pixels(&self) -> usize {
        self.width as usize * self.height as usize
    }

    /// The pixel rays, computed on first use.
    pub(crate) fn rays(&self) -> &CameraRays {
        self.rays.get_or_init(|| CameraRays::new(self.width, self.height, self.hfov_deg))
    }
}

impl Default for CameraSpec {
    /// 128 × 128 pixels, 90° horizontal field of view (the SoundSpaces default).
    fn default() -> Self {
        CameraSpec { width: 128, height: 128, hfov_deg: 90.0, rays: Arc::new(OnceLock::new()) }
    }
}

impl PartialEq for CameraSpec {
    fn eq(&self, other: &Self) -> bool {
        self.width == other.width && self.height == other.height && self.hfov_deg.to_bits() == other.hfov_deg.to_bits()
    }
}

impl Eq for CameraSpec {}

impl Hash for CameraSpec {
    fn hash<H: Hasher>(&self, state: &mut H) {
        (self.width, self.height, self.hfov_deg.to_bits()).hash(state);
    }
}

impl CameraRays {
    fn new(width: u32, height: u32, hfov_deg: f32) -> CameraRays {
        let tan_x = (hfov_deg.to_radians() * 0.5).tan();
        let tan_y = tan_x * height as f32 / width as f32;
        let mut rays = Vec::with_capacity(width as usize * height as usize);
        for row in 0..height {
            let y = (1.0 - 2.0 * (row as f32 + 0.5) / height as f32) * tan_y;
            for col in 0..width {
                let x = (2.0 * (col as f32 + 0.5) / width as f32 - 1.0) * tan_x;
                let d = Vec3::new(x, y, -1.0).normalize();
                rays.push([d.x, d.y, d.z, -d.z]);
            }
        }
        CameraRays { rays }
    }
}

/// A camera pose: eye position in metres and heading `yaw_deg` in degrees (0 faces −z, +90 faces
/// −x: counter-clockwise seen from above). The camera looks horizontally, y up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Eye position in metres.
    pub eye: Vec3,
    /// Heading in degrees.
    pub yaw_deg: f32,
}

impl Pose {
    /// Checks that the eye and heading are finite (the error names the bad value).
    pub fn validate(&self) -> Result<()> {
        if !self.eye.is_finite() {
            return Err(Error::invalid("position", format!("{:?}", self.eye.to_array()), "expected finite metres"));
        }
        if !self.yaw_deg.is_finite() {
            return Err(Error::invalid("yaw", self.yaw_deg, "expected finite degrees"));
        }
        Ok(())
    }

    /// `(cos, sin)` of the yaw, for [`Pose::rotate`].
    pub fn yaw_cos_sin(&self) -> (f32, f32) {
        let (s, c) = self.yaw_deg.to_radians().sin_cos();
        (c, s)
    }

    /// Rotates a camera-frame direction into the world frame (rotation about +y by the yaw).
    #[inline(always)]
    pub fn rotate(cos_sin: (f32, f32), d: [f32; 4]) -> Vec3 {
        let (c, s) = cos_sin;
        Vec3::new(d[0] * c + d[2] * s, d[1], -d[0] * s + d[2] * c)
    }

    /// World-frame viewing direction (the optical axis), unit length.
    pub fn forward(&self) -> Vec3 {
        Pose::rotate(self.yaw_cos_sin(), [0.0, 0.0, -1.0, 1.0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_specs_name_the_value() {
        for (w, h, f, name) in [
            (0, 128, 90.0, "width"),
            (100_000, 128, 90.0, "width"),
            (128, 0, 90.0, "height"),
            (128, 128, 180.0, "hfov"),
        ] {
            let e = CameraSpec::new(w, h, f).unwrap_err().to_string();
            assert!(e.contains(name), "{e}");
        }
        assert!(CameraSpec::new(128, 128, f32::NAN).is_err());
        assert!(CameraSpec::new(128, 128, 0.0).is_err());
        assert!(CameraSpec::new(1, 4096, 179.0).is_ok());
        assert!(CameraSpec::from_user(-5, 10, 90.0).unwrap_err().to_string().contains("-5"));
        assert!(CameraSpec::from_user(10, 1 << 40, 90.0).unwrap_err().to_string().contains("height"));
        assert_eq!(CameraSpec::from_user(128, 128, 90.0).unwrap(), CameraSpec::default());
        let (a, b) = (CameraSpec::shared(7, 5, 33.0).unwrap(), CameraSpec::shared(7, 5, 33.0).unwrap());
        assert!(Arc::ptr_eq(&a.rays, &b.rays), "the same spec shares its pixel rays");
    }

    #[test]
    fn square_pixels_and_centre_rays() {
        let spec = CameraSpec::new(4, 2, 90.0).unwrap();
        let vfov_tan = (spec.vfov_deg().to_radians() / 2.0).tan();
        assert!((vfov_tan - 0.5).abs() < 1e-6);
        let rays = &spec.rays().rays;
        // Pixel (row 0, col 0) is top-left: x < 0, y > 0; its direction through the pixel centre.
        let d = Vec3::new(-0.75, 0.25, -1.0).normalize();
        assert!((Vec3::new(rays[0][0], rays[0][1], rays[0][2]) - d).length() < 1e-6);
        assert!((rays[0][3] + rays[0][2]).abs() < 1e-7);
        assert_eq!(spec, CameraSpec::new(4, 2, 90.0).unwrap());
        assert_eq!(CameraSpec::default(), CameraSpec::new(128, 128, 90.0).unwrap());
    }

    #[test]
    fn yaw_rotates_counter_clockwise_seen_from_above() {
        let f = |yaw| Pose { eye: Vec3::ZERO, yaw_deg: yaw }.forward();
        assert!((f(0.0) - Vec3::NEG_Z).length() < 1e-6);
        assert!((f(90.0) - Vec3::NEG_X).length() < 1e-6);
        assert!((f(180.0) - Vec3::Z).length() < 1e-6);
        assert!((f(270.0) - Vec3::X).length() < 1e-6);
    }
}
