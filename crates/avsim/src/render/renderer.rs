//! Depth and RGB frames by raycasting every pixel of a pinhole camera against the scene's BVH.
//!
//! Depth is z-depth in metres (distance along the optical axis, as Habitat returns), 0.0 where no
//! geometry is hit. RGB is row-major `H × W × 3` sRGB bytes. Nothing is allocated per frame by
//! [`render_into`]; the camera's pixel rays are computed once per [`CameraSpec`].

use super::camera::{CameraSpec, Pose};
use super::shading::{lambert, linear_to_srgb8, pattern_factor};
use crate::error::{Error, Result};
use crate::geometry::{RayHitUv, PACKET_RAYS};
use crate::math::Vec3;
use crate::scene::Scene;

/// Longest ray of a camera, in metres (beyond it a pixel counts as "no geometry").
pub const MAX_RENDER_DISTANCE_M: f32 = 1000.0;

/// Side of the square pixel tiles traced as one ray packet.
const TILE: usize = 4;
const _: () = assert!(TILE * TILE == PACKET_RAYS, "a tile is one packet");

/// Which images to render.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Sensors {
    /// Z-depth in metres.
    pub depth: bool,
    /// sRGB colour.
    pub rgb: bool,
}

impl Sensors {
    /// Depth only.
    pub const DEPTH: Sensors = Sensors { depth: true, rgb: false };
    /// Colour only.
    pub const RGB: Sensors = Sensors { depth: false, rgb: true };
    /// Depth and colour.
    pub const BOTH: Sensors = Sensors { depth: true, rgb: true };
}

/// A rendered frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Frame {
    /// Z-depth in metres, row-major `H × W`, 0.0 where nothing is hit.
    pub depth: Option<Vec<f32>>,
    /// sRGB colour, row-major `H × W × 3`.
    pub rgb: Option<Vec<u8>>,
}

impl Frame {
    /// Heap bytes held by the images (for byte-bounded caches).
    pub fn bytes(&self) -> usize {
        self.depth.as_ref().map_or(0, |d| d.len() * 4) + self.rgb.as_ref().map_or(0, |c| c.len())
    }
}

/// Renders into caller-owned buffers: `depth` of `W·H` floats and/or `rgb` of `W·H·3` bytes.
///
/// `eye` is the camera position in metres, `yaw_deg` the heading (0 faces −z, +90 faces −x).
/// Errors name the bad value: non-finite pose, or a buffer of the wrong length.
pub fn render_into(
    scene: &Scene,
    eye: Vec3,
    yaw_deg: f32,
    camera: &CameraSpec,
    mut depth: Option<&mut [f32]>,
    mut rgb: Option<&mut [u8]>,
) -> Result<()> {
    let pose = Pose { eye, yaw_deg };
    pose.validate()?;
    let n = camera.num_pixels();
    if let Some(d) = depth.as_deref() {
        if d.len() != n {
            return Err(Error::invalid("depth", format!("buffer of {} floats", d.len()), format!("expected {n}")));
        }
    }
    if let Some(c) = rgb.as_deref() {
        if c.len() != 3 * n {
            return Err(Error::invalid("rgb", format!("buffer of {} bytes", c.len()), format!("expected {}", 3 * n)));
        }
    }
    let cos_sin = pose.yaw_cos_sin();
    let rays = &camera.rays().rays;
    let mesh = &scene.mesh;
    let (width, height) = (camera.width() as usize, camera.height() as usize);
    // Pixels go in TILE × TILE packets (fewer at the right and bottom edges).
    for y0 in (0..height).step_by(TILE) {
        for x0 in (0..width).step_by(TILE) {
            // Per pixel of the tile: its index, world direction and ray length → z-depth factor.
            let mut pixels = [(0usize, 0.0f32); PACKET_RAYS];
            let mut dirs = [Vec3::ZERO; PACKET_RAYS];
            let mut len = 0;
            for y in y0..(y0 + TILE).min(height) {
                for x in x0..(x0 + TILE).min(width) {
                    let Some(ray) = rays.get(y * width + x) else { continue };
                    (pixels[len], dirs[len]) = ((y * width + x, ray[3]), Pose::rotate(cos_sin, *ray));
                    len += 1;
                }
            }
            let hits = scene.rays.cast_uv_packet(eye, &dirs, len, MAX_RENDER_DISTANCE_M);
            for ((&(i, z_scale), &dir), hit) in pixels.iter().zip(&dirs).zip(hits).take(len) {
                if let Some(d) = depth.as_deref_mut().and_then(|d| d.get_mut(i)) {
                    *d = hit.map_or(0.0, |h| h.hit.distance * z_scale);
                }
                if let Some(c) = rgb.as_deref_mut().and_then(|c| c.get_mut(3 * i..3 * i + 3)) {
                    let colour = hit.map_or([0; 3], |h| shade(mesh, eye, dir, &h));
                    c.copy_from_slice(&colour);
                }
            }
        }
    }
    Ok(())
}

/// Colour of one hit: albedo (× interpolated vertex colour) × pattern × lighting, to sRGB.
fn shade(mesh: &crate::geometry::TriangleMesh, eye: Vec3, dir: Vec3, h: &RayHitUv) -> [u8; 3] {
    let t = h.hit.triangle as usize;
    let material = mesh.triangle_materials.get(t).and_then(|&m| mesh.materials.get(m as usize));
    let mut albedo = material.map_or([0.8; 3], |m| m.albedo);
    if let (Some(colors), Some(tri)) = (&mesh.vertex_colors, mesh.triangles.get(t)) {
        let mut c = [0.0f32; 3];
        for (v, w) in tri.iter().zip(h.barycentric) {
            let vc = colors.get(*v as usize).copied().unwrap_or([1.0; 3]);
            for k in 0..3 {
                c[k] += w * vc[k];
            }
        }
        for k in 0..3 {
            albedo[k] *= c[k];
        }
    }
    let p = eye + dir * h.hit.distance;
    let factor = material.map_or(1.0, |m| pattern_factor(&m.pattern, p, h.hit.normal)) * lambert(h.hit.normal, dir);
    linear_to_srgb8(albedo.map(|a| a * factor))
}

/// Renders one frame of the requested sensors into new buffers.
pub fn render(scene: &Scene, eye: Vec3, yaw_deg: f32, camera: &CameraSpec, sensors: Sensors) -> Result<Frame> {
    let n = camera.num_pixels();
    let mut depth = sensors.depth.then(|| vec![0.0f32; n]);
    let mut rgb = sensors.rgb.then(|| vec![0u8; 3 * n]);
    render_into(scene, eye, yaw_deg, camera, depth.as_deref_mut(), rgb.as_deref_mut())?;
    Ok(Frame { depth, rgb })
}
