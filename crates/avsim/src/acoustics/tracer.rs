//! Source-centric stochastic ray tracing: one pass from the source deposits reflected energy at
//! every receiver sphere, per octave band, early part by direction of arrival.
//!
//! Method. `num_rays` directions from a Fibonacci sphere with a seeded random rotation and per-ray
//! jitter inside its cell; each ray starts with energy `4π / num_rays` in every band, so that the
//! volume-receiver estimator (energy × chord length / sphere volume) yields energy in the same units
//! as the direct path's `1/d²`. At each hit the band energies are multiplied by `1 − α_band`; the ray
//! continues in the specular direction, or with probability `scattering` in a cosine-weighted
//! (Lambertian) direction. Only reflected segments deposit (the direct path is exact, see
//! [`super::direct`]). Air absorption depends only on path length, so it is applied afterwards per
//! time bin ([`super::field`]).
//!
//! Determinism: rays are processed in fixed chunks, each with its own `ChaCha8Rng` seeded from
//! (seed, chunk); deposits are added as fixed-point integers into one accumulator per worker, and
//! the workers' accumulators are summed. Integer addition is associative, so the sums are
//! bit-identical whatever the thread count, chunk-to-worker assignment or reduction order.

use super::config::{AcousticConfig, SPEED_OF_SOUND_M_S};
use super::receivers::ReceiverGrid;
use crate::geometry::NUM_BANDS;
use crate::math::Vec3;
use crate::scene::Scene;
use crate::seed::{mix, ACOUSTICS};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// Fixed-point scale of the deposit counters: 2⁴⁰ (resolution ≈ 1e-12 of the direct energy at 1 m).
const FIXED_SCALE: f64 = (1u64 << 40) as f64;
/// Rays per deterministic work chunk.
const CHUNK_RAYS: usize = 64;
/// Offset of a reflected ray's origin along the surface normal, in metres.
const SURFACE_OFFSET_M: f32 = 1e-4;

/// Raw traced energies before air absorption, in units of squared amplitude (direct path = 1/d²).
pub struct TracedEnergy {
    /// `[receiver][early_bin][sector][band]`.
    pub early: Vec<f32>,
    /// `[receiver][late_bin][band]`.
    pub late: Vec<f32>,
    /// Reflections followed in total (for statistics).
    pub reflections: u64,
}

/// Fixed-point counters of one worker.
struct Accumulator {
    early: Vec<u64>,
    late: Vec<u64>,
}

impl Accumulator {
    #[inline]
    fn add(slot: &mut [u64], energy: &[f32; NUM_BANDS], weight: f32) {
        let w = weight as f64 * FIXED_SCALE;
        for (s, &e) in slot.iter_mut().zip(energy) {
            *s = s.wrapping_add((e as f64 * w) as u64);
        }
    }

    /// Integer sum: associative, so any reduction order gives the same bits.
    fn merge(mut self, other: Accumulator) -> Accumulator {
        self.early.iter_mut().zip(&other.early).for_each(|(a, b)| *a = a.wrapping_add(*b));
        self.late.iter_mut().zip(&other.late).for_each(|(a, b)| *a = a.wrapping_add(*b));
        self
    }
}

/// The i-th of `n` Fibonacci-sphere directions (unit vectors, evenly spread).
fn fibonacci_direction(i: usize, n: usize) -> Vec3 {
    let golden = std::f32::consts::PI * (3.0 - 5f32.sqrt());
    let y = 1.0 - (2 * i + 1) as f32 / n as f32;
    let r = (1.0 - y * y).max(0.0).sqrt();
    let phi = golden * i as f32;
    Vec3::new(r * phi.cos(), y, r * phi.sin())
}

/// A uniformly random unit vector.
fn random_unit(rng: &mut ChaCha8Rng) -> Vec3 {
    let y = 2.0 * rng.random::<f32>() - 1.0;
    let phi = std::f32::consts::TAU * rng.random::<f32>();
    let r = (1.0 - y * y).max(0.0).sqrt();
    Vec3::new(r * phi.cos(), y, r * phi.sin())
}

/// A cosine-weighted direction in the hemisphere around unit normal `n`.
pub(crate) fn lambertian(n: Vec3, rng: &mut ChaCha8Rng) -> Vec3 {
    let u1 = rng.random::<f32>();
    let phi = std::f32::consts::TAU * rng.random::<f32>();
    let r = u1.sqrt();
    let helper = if n.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
    let t = n.cross(helper).normalize();
    let b = n.cross(t);
    (t * (r * phi.cos()) + b * (r * phi.sin()) + n * (1.0 - u1).max(0.0).sqrt()).normalize_or(n)
}

/// The initial direction of ray `i`: Fibonacci point rotated by a seeded rotation, jittered
/// within its cell (angular radius ≈ √(4π/n)/2).
fn ray_direction(i: usize, n: usize, rotation: [Vec3; 3], rng: &mut ChaCha8Rng) -> Vec3 {
    let f = fibonacci_direction(i, n);
    let d = rotation[0] * f.x + rotation[1] * f.y + rotation[2] * f.z;
    let jitter = 0.5 * (4.0 * std::f32::consts::PI / n as f32).sqrt();
    let j = random_unit(rng);
    (d + (j - d * j.dot(d)) * jitter * rng.random::<f32>()).normalize_or(d)
}

/// Azimuth sector of a sound arriving from unit direction `from` (pointing from the receiver
/// towards where the sound comes from): azimuth 0 = from −z, 90° = from −x.
pub(crate) fn sector_of(from: Vec3, sectors: usize) -> usize {
    let az = (-from.x).atan2(-from.z).to_degrees().rem_euclid(360.0);
    let width = 360.0 / sectors as f32;
    (((az + 0.5 * width) / width).floor() as usize) % sectors
}

/// Traces `config.num_rays` rays from `source` and deposits reflected energy at `receivers`.
/// Inputs are validated by the caller ([`super::field::AcousticField::trace`]).
pub fn trace(scene: &Scene, source: Vec3, receivers: &[Vec3], config: &AcousticConfig) -> TracedEnergy {
    let grid = ReceiverGrid::new(receivers, config.receiver_radius_m);
    let (num_early, num_late) = (config.num_early_bins(), config.num_late_bins());
    let sectors = config.azimuth_sectors as usize;
    let early_len = receivers.len() * num_early * sectors * NUM_BANDS;
    let late_len = receivers.len() * num_late * NUM_BANDS;
    let n = config.num_rays as usize;
    let mut rot_rng = ChaCha8Rng::seed_from_u64(mix(config.seed, 0x005E_ED0F_5A7E, ACOUSTICS));
    let a = random_unit(&mut rot_rng);
    let helper = if a.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
    let b = a.cross(helper).normalize();
    let rotation = [a, b, a.cross(b)];
    let r = config.receiver_radius_m;
    let inv_volume = 1.0 / (4.0 / 3.0 * std::f32::consts::PI * r * r * r);
    let ray_energy = 4.0 * std::f32::consts::PI / n as f32;
    let max_path = config.max_duration_s * SPEED_OF_SOUND_M_S;
    let threshold = 10f32.powf(-config.energy_threshold_db / 10.0) * ray_energy;
    let early_bin_s = config.early_bin_ms / 1000.0;
    let late_bin_s = config.late_bin_ms / 1000.0;
    let early_s = config.early_s();
    let materials: Vec<([f32; NUM_BANDS], f32)> =
        scene.mesh.materials.iter().map(|m| (m.absorption.map(|a| (1.0 - a).clamp(0.0, 1.0)), m.scattering)).collect();

    let num_chunks = n.div_ceil(CHUNK_RAYS);
    // One accumulator per worker (not per chunk: each holds the whole field); chunks are dealt to
    // workers round-robin.
    let workers = rayon::current_num_threads().clamp(1, num_chunks);
    let (acc, reflections) = (0..workers)
        .into_par_iter()
        .map(|worker| {
            let mut acc = Accumulator { early: vec![0; early_len], late: vec![0; late_len] };
            let mut reflections = 0u64;
            for chunk in (worker..num_chunks).step_by(workers) {
                let mut rng = ChaCha8Rng::seed_from_u64(mix(config.seed, chunk as u64 + 1, ACOUSTICS));
                for i in chunk * CHUNK_RAYS..((chunk + 1) * CHUNK_RAYS).min(n) {
                    let mut dir = ray_direction(i, n, rotation, &mut rng);
                    let mut pos = source;
                    let mut energy = [ray_energy; NUM_BANDS];
                    let mut travelled = 0.0f32;
                    for order in 0..=config.max_order {
                        let remaining = max_path - travelled;
                        if remaining <= 0.0 {
                            break;
                        }
                        let hit = scene.rays.cast(pos, dir, remaining);
                        let seg = hit.map_or(remaining, |h| h.distance);
                        if order > 0 {
                            let sector = sector_of(-dir, sectors);
                            grid.for_each_crossing(pos, dir, seg, |c| {
                                let t = (travelled + c.t_closest) / SPEED_OF_SOUND_M_S;
                                let w = c.chord * inv_volume;
                                let rid = c.receiver as usize;
                                if t < early_s {
                                    let bin = ((t / early_bin_s) as usize).min(num_early - 1);
                                    let at = ((rid * num_early + bin) * sectors + sector) * NUM_BANDS;
                                    Accumulator::add(&mut acc.early[at..at + NUM_BANDS], &energy, w);
                                } else {
                                    let bin = (((t - early_s) / late_bin_s) as usize).min(num_late - 1);
                                    let at = (rid * num_late + bin) * NUM_BANDS;
                                    Accumulator::add(&mut acc.late[at..at + NUM_BANDS], &energy, w);
                                }
                            });
                        }
                        let Some(hit) = hit else { break };
                        travelled += seg;
                        reflections += 1;
                        let (keep, scattering) =
                            materials
                                .get(scene.mesh.triangle_materials.get(hit.triangle as usize).copied().unwrap_or(0)
                                    as usize)
                                .copied()
                                .unwrap_or(([1.0; NUM_BANDS], 0.0));
                        let mut strongest = 0.0f32;
                        for (e, k) in energy.iter_mut().zip(keep) {
                            *e *= k;
                            strongest = strongest.max(*e);
                        }
                        if strongest < threshold {
                            break;
                        }
                        let point = pos + dir * seg;
                        let normal = hit.normal;
                        dir = if rng.random::<f32>() < scattering {
                            lambertian(normal, &mut rng)
                        } else {
                            (dir - normal * (2.0 * dir.dot(normal))).normalize_or(normal)
                        };
                        pos = point + normal * SURFACE_OFFSET_M;
                    }
                }
            }
            (acc, reflections)
        })
        .reduce_with(|a, b| (a.0.merge(b.0), a.1 + b.1))
        .unwrap_or_else(|| (Accumulator { early: vec![0; early_len], late: vec![0; late_len] }, 0));

    let to_f32 = |v: &u64| (*v as f64 / FIXED_SCALE) as f32;
    TracedEnergy {
        early: acc.early.iter().map(to_f32).collect(),
        late: acc.late.iter().map(to_f32).collect(),
        reflections,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sectors_follow_the_yaw_convention() {
        assert_eq!(sector_of(Vec3::NEG_Z, 8), 0); // from the front at yaw 0
        assert_eq!(sector_of(Vec3::NEG_X, 8), 2); // from azimuth 90°
        assert_eq!(sector_of(Vec3::Z, 8), 4);
        assert_eq!(sector_of(Vec3::X, 8), 6);
    }

    #[test]
    fn fibonacci_directions_are_unit_and_balanced() {
        let n = 1000;
        let mean: Vec3 = (0..n).map(|i| fibonacci_direction(i, n)).sum::<Vec3>() / n as f32;
        assert!(mean.length() < 0.01, "{mean:?}");
        assert!((0..n).all(|i| (fibonacci_direction(i, n).length() - 1.0).abs() < 1e-5));
    }
}
