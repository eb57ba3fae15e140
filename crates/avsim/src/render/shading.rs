//! Surface colour: material albedo (or vertex colour) × procedural pattern × Lambert shading,
//! encoded to sRGB bytes.
//!
//! Patterns are evaluated from the hit point in world metres, in the plane of the surface
//! (floor/ceiling: x–z; walls: their horizontal axis and y), with a cheap integer hash, so they are
//! deterministic and independent of the camera.

use crate::geometry::SurfacePattern;
use crate::math::Vec3;
use std::sync::OnceLock;

/// Direction towards the fixed directional light (unit; from above, slightly off-axis so that
/// walls of different orientation get different shades).
const LIGHT_DIR: Vec3 = Vec3::new(0.348_16, 0.870_39, 0.348_16);
/// Ambient share of the lighting.
const AMBIENT: f32 = 0.28;
/// Directional light share.
const DIFFUSE: f32 = 0.52;
/// Head-light share (light from the camera, so surfaces facing the viewer stay readable).
const HEADLIGHT: f32 = 0.20;

/// Lambert shading factor for a surface of unit `normal` (facing the viewer) seen along `view`.
#[inline]
pub fn lambert(normal: Vec3, view: Vec3) -> f32 {
    AMBIENT + DIFFUSE * normal.dot(LIGHT_DIR).max(0.0) + HEADLIGHT * normal.dot(view).abs()
}

/// 32-bit integer hash (Wellons' lowbias32) of three lattice coordinates.
#[inline]
fn hash3(x: i32, y: i32, z: i32) -> u32 {
    let mut h = (x as u32).wrapping_mul(0x8da6_b343)
        ^ (y as u32).wrapping_mul(0xd816_3841)
        ^ (z as u32).wrapping_mul(0xcb1a_b31f);
    h ^= h >> 16;
    h = h.wrapping_mul(0x7feb_352d);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846c_a68b);
    h ^= h >> 16;
    h
}

/// Hash to [0, 1).
#[inline]
fn unit_hash(x: i32, y: i32, z: i32) -> f32 {
    (hash3(x, y, z) >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// Trilinear value noise in [0, 1) with smoothstep weights, lattice spacing 1.
fn value_noise(p: Vec3) -> f32 {
    let f = p.floor();
    let (ix, iy, iz) = (f.x as i32, f.y as i32, f.z as i32);
    let t = p - f;
    let w = t * t * (Vec3::splat(3.0) - 2.0 * t);
    let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
    let corner = |dx, dy, dz| unit_hash(ix + dx, iy + dy, iz + dz);
    let x00 = lerp(corner(0, 0, 0), corner(1, 0, 0), w.x);
    let x10 = lerp(corner(0, 1, 0), corner(1, 1, 0), w.x);
    let x01 = lerp(corner(0, 0, 1), corner(1, 0, 1), w.x);
    let x11 = lerp(corner(0, 1, 1), corner(1, 1, 1), w.x);
    lerp(lerp(x00, x10, w.y), lerp(x01, x11, w.y), w.z)
}

/// Brightness factor of `pattern` at world point `p` (metres) on a surface of unit `normal`.
pub fn pattern_factor(pattern: &SurfacePattern, p: Vec3, normal: Vec3) -> f32 {
    let n = normal.abs();
    // In-plane coordinates (a: horizontal, b: the other axis) and whether the surface is horizontal.
    let (a, b, horizontal) = if n.y >= n.x && n.y >= n.z {
        (p.x, p.z, true)
    } else if n.x >= n.z {
        (p.z, p.y, false)
    } else {
        (p.x, p.y, false)
    };
    match *pattern {
        SurfacePattern::Plain => 1.0,
        SurfacePattern::Checker { cell_m } if cell_m > 0.0 => {
            let parity = ((a / cell_m).floor() as i64 + (b / cell_m).floor() as i64) & 1;
            if parity == 0 {
                1.0
            } else {
                0.78
            }
        }
        SurfacePattern::Planks { width_m } if width_m > 0.0 => {
            let across = b / width_m;
            let plank = across.floor() as i32;
            // Staggered plank ends every 1.2 m, a dark seam between planks.
            let length = 1.2;
            let along = ((a + unit_hash(plank, 0, 7) * length) / length).floor() as i32;
            if across - across.floor() < 0.06 {
                0.62
            } else {
                0.82 + 0.18 * unit_hash(plank, along, 11)
            }
        }
        SurfacePattern::Stripes { period_m } if period_m > 0.0 => {
            let v = if horizontal { a } else { b };
            if (v / period_m).fract().abs() < 0.5 {
                1.0
            } else {
                0.84
            }
        }
        SurfacePattern::Noise { scale_m } if scale_m > 0.0 => {
            let q = p / scale_m;
            0.72 + 0.28 * (0.65 * value_noise(q) + 0.35 * value_noise(q * 2.7 + Vec3::splat(17.0)))
        }
        _ => 1.0,
    }
}

/// Size of the linear → sRGB lookup table.
const SRGB_LUT_SIZE: usize = 4096;

fn srgb_lut() -> &'static [u8; SRGB_LUT_SIZE] {
    static LUT: OnceLock<[u8; SRGB_LUT_SIZE]> = OnceLock::new();
    LUT.get_or_init(|| {
        let mut lut = [0u8; SRGB_LUT_SIZE];
        for (i, v) in lut.iter_mut().enumerate() {
            let c = i as f32 / (SRGB_LUT_SIZE - 1) as f32;
            let s = if c <= 0.003_130_8 { 12.92 * c } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 };
            *v = (s * 255.0 + 0.5).clamp(0.0, 255.0) as u8;
        }
        lut
    })
}

/// Encodes linear RGB in [0, 1] (clamped) to sRGB bytes.
#[inline]
pub fn linear_to_srgb8(rgb: [f32; 3]) -> [u8; 3] {
    let lut = srgb_lut();
    rgb.map(|c| {
        let i = (c.clamp(0.0, 1.0) * (SRGB_LUT_SIZE - 1) as f32 + 0.5) as usize;
        lut[i.min(SRGB_LUT_SIZE - 1)]
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_matches_the_formula_at_known_points() {
        assert_eq!(linear_to_srgb8([0.0, 1.0, 0.5]), [0, 255, 188]);
        assert_eq!(linear_to_srgb8([-1.0, 2.0, f32::NAN])[..2], [0, 255]);
    }

    #[test]
    fn patterns_are_deterministic_and_vary_over_the_surface() {
        let up = Vec3::Y;
        for pattern in [
            SurfacePattern::Checker { cell_m: 0.3 },
            SurfacePattern::Planks { width_m: 0.15 },
            SurfacePattern::Stripes { period_m: 0.2 },
            SurfacePattern::Noise { scale_m: 0.1 },
        ] {
            let values: Vec<f32> = (0..64)
                .map(|i| pattern_factor(&pattern, Vec3::new(i as f32 * 0.037, 0.0, i as f32 * 0.051), up))
                .collect();
            let again: Vec<f32> = (0..64)
                .map(|i| pattern_factor(&pattern, Vec3::new(i as f32 * 0.037, 0.0, i as f32 * 0.051), up))
                .collect();
            assert_eq!(values, again);
            let (lo, hi) = values.iter().fold((f32::MAX, f32::MIN), |(l, h), &v| (l.min(v), h.max(v)));
            assert!(hi - lo > 0.1 && lo > 0.5 && hi <= 1.0, "{pattern:?}: {lo}..{hi}");
        }
        assert_eq!(pattern_factor(&SurfacePattern::Plain, Vec3::ONE, up), 1.0);
    }

    #[test]
    fn lighting_distinguishes_surface_orientations() {
        let view = Vec3::NEG_Z;
        let floor = lambert(Vec3::Y, view);
        let ceiling = lambert(Vec3::NEG_Y, view);
        let wall = lambert(Vec3::Z, view);
        assert!(floor > wall && wall > ceiling, "{floor} {wall} {ceiling}");
        assert!((LIGHT_DIR.length() - 1.0).abs() < 1e-3);
    }
}
