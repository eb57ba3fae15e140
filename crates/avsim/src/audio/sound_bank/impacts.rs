//! Impact sounds: knocking, clock ticks, typing and footsteps. Each impact is modal: a strike
//! excites the struck body's modes (a door panel, a floor, a key cap; [`random_modes`]), and
//! the contact itself radiates a broadband click — the part of a real knock or step that
//! reaches several kHz, which a low thud alone lacks.

use super::modal::{add_resonance, add_strike, click_gain, random_modes, Mode};
use super::synth::*;
use rand_chacha::ChaCha8Rng;

/// A struck body and how it is struck.
#[derive(Clone, Copy, Debug)]
struct Surface {
    /// Band of the body's modes, Hz.
    modes_hz: (f32, f32),
    /// Number of modes.
    num_modes: usize,
    /// Quality factor of the modes (decay = q / (π f)).
    q: f32,
    /// Contact time of a strike, seconds (shorter = harder, brighter).
    contact_s: f32,
    /// Band of the contact click, Hz.
    click_hz: (f32, f32),
    /// Decay of the contact click, seconds.
    click_decay_s: f32,
    /// Share of a strike's energy in the click rather than the body's ring (0–1).
    click_share: f32,
}

/// The modes of one body: fixed for a whole sound, since it is one door, one floor.
fn modes_of(rng: &mut ChaCha8Rng, surface: &Surface) -> Vec<Mode> {
    random_modes(rng, surface.num_modes, surface.modes_hz.0, surface.modes_hz.1, surface.q)
}

/// Adds strikes `(at_s, strength)` on one body: its modes driven by all the strikes, plus a
/// click per strike.
fn strike_all(out: &mut [f32], rng: &mut ChaCha8Rng, surface: &Surface, modes: &[Mode], strikes: &[(f32, f32)]) {
    let mut excitation = vec![0.0; out.len()];
    let click = click_gain(modes, surface.contact_s, surface.click_decay_s, surface.click_share);
    for &(at, strength) in strikes {
        add_strike(&mut excitation, at, strength, surface.contact_s);
        let (lo, hi) = surface.click_hz;
        add_click(out, rng, at, surface.click_decay_s, lo, hi, click * strength);
    }
    add_resonance(out, &excitation, modes, 1.0);
}

/// Knocking: groups of 2–5 knocks separated by short pauses, on a wooden door (knuckles), a
/// table top, a steel door (which rings), again a wooden door, and a fist on a heavy door.
pub fn knocking(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let mut out = vec![0.0; samples(6.0)];
    let surface = match variant % 5 {
        0 | 3 => Surface {
            modes_hz: (110.0, 4000.0),
            num_modes: 16,
            q: 25.0,
            contact_s: 0.3e-3,
            click_hz: (500.0, 8000.0),
            click_decay_s: 1.0e-3,
            click_share: 0.3,
        },
        1 => Surface {
            modes_hz: (250.0, 5000.0),
            num_modes: 14,
            q: 35.0,
            contact_s: 0.25e-3,
            click_hz: (1000.0, 10_000.0),
            click_decay_s: 0.8e-3,
            click_share: 0.35,
        },
        2 => Surface {
            modes_hz: (180.0, 6000.0),
            num_modes: 18,
            q: 250.0,
            contact_s: 0.15e-3,
            click_hz: (1500.0, 12_000.0),
            click_decay_s: 0.6e-3,
            click_share: 0.2,
        },
        _ => Surface {
            modes_hz: (70.0, 2500.0),
            num_modes: 14,
            q: 20.0,
            contact_s: 1.5e-3,
            click_hz: (300.0, 5000.0),
            click_decay_s: 2.0e-3,
            click_share: 0.25,
        },
    };
    let modes = modes_of(rng, &surface);
    let knocks = 2 + variant % 4;
    let gap = uniform(rng, 0.12, 0.22);
    let groups = 2 + variant % 2;
    let mut strikes = Vec::new();
    let mut t = 0.05;
    for _ in 0..groups {
        for _ in 0..knocks {
            strikes.push((t, uniform(rng, 0.7, 1.0)));
            t += gap;
        }
        t += uniform(rng, 0.25, 0.45);
    }
    strike_all(&mut out, rng, &surface, &modes, &strikes);
    truncate_to(out, t.max(1.0))
}

/// Clocks: tick-tock at 2 Hz (two clocks), a fast kitchen timer and a grandfather clock. A tick is
/// the escapement's steel parts colliding: a sharp click up to 15 kHz and tiny metal modes at
/// 2–9 kHz, with tick and tock slightly different; the grandfather's case adds wooden modes.
pub fn clock(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let (rate, len, lo_hz) = match variant % 4 {
        0 => (2.0, 4.0, uniform(rng, 2000.0, 3000.0)),
        1 => (2.0, 3.0, uniform(rng, 2500.0, 4000.0)),
        2 => (5.0, 2.0, uniform(rng, 3000.0, 4500.0)),
        _ => (2.0, 4.0, uniform(rng, 1000.0, 1500.0)),
    };
    let mut out = vec![0.0; samples(len)];
    let metal = Surface {
        modes_hz: (lo_hz, 3.0 * lo_hz),
        num_modes: 8,
        q: 150.0,
        contact_s: 0.05e-3,
        click_hz: (2000.0, 15_000.0),
        click_decay_s: 0.3e-3,
        click_share: 0.5,
    };
    let ticks = (len * rate).round() as usize;
    for parity in 0..2 {
        let modes = modes_of(rng, &metal);
        let strikes: Vec<(f32, f32)> =
            (parity..ticks).step_by(2).map(|k| (k as f32 / rate + 0.01, if parity == 0 { 1.0 } else { 0.8 })).collect();
        strike_all(&mut out, rng, &metal, &modes, &strikes);
        if variant % 4 == 3 {
            let case = Surface {
                modes_hz: (150.0, 2500.0),
                num_modes: 10,
                q: 40.0,
                contact_s: 0.5e-3,
                click_hz: (500.0, 6000.0),
                click_decay_s: 1.0e-3,
                click_share: 0.3,
            };
            let case_modes = modes_of(rng, &case);
            strike_all(&mut out, rng, &case, &case_modes, &strikes);
        }
    }
    out
}

/// Typing on a keyboard: irregular key presses (5–10 per second), each a key-cap click (plastic
/// modes 1–6 kHz, contact noise up to 12 kHz) and the key bottoming out on the case (a duller
/// knock), then a softer release; the space bar is lower and rattles. Variants differ in key
/// feel (mechanical, laptop, membrane, clicky).
pub fn typing(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let len = uniform(rng, 3.0, 5.0);
    let mut out = vec![0.0; samples(len)];
    let rate = uniform(rng, 5.0, 10.0);
    let (click_hi, click_share, contact) =
        [(12_000.0, 0.5, 0.15e-3), (9000.0, 0.4, 0.25e-3), (7000.0, 0.3, 0.4e-3), (14_000.0, 0.6, 0.1e-3)][variant % 4];
    let key = Surface {
        modes_hz: (1000.0, 6000.0),
        num_modes: 10,
        q: 15.0,
        contact_s: contact,
        click_hz: (1500.0, click_hi),
        click_decay_s: 0.5e-3,
        click_share,
    };
    let case = Surface {
        modes_hz: (250.0, 3000.0),
        num_modes: 10,
        q: 12.0,
        contact_s: 0.5e-3,
        click_hz: (500.0, 6000.0),
        click_decay_s: 0.8e-3,
        click_share: 0.3,
    };
    let space = Surface { modes_hz: (150.0, 1500.0), q: 20.0, ..case };
    let (key_modes, case_modes, space_modes) = (modes_of(rng, &key), modes_of(rng, &case), modes_of(rng, &space));
    let (mut keys, mut cases, mut spaces) = (Vec::new(), Vec::new(), Vec::new());
    let mut t = 0.05;
    while t < len - 0.1 {
        let gain = uniform(rng, 0.5, 1.0);
        // The case and the space bar are heavier than a key cap: a stroke moves them less.
        if uniform(rng, 0.0, 1.0) < 0.12 {
            spaces.push((t, 0.4 * gain));
        } else {
            keys.push((t, gain));
            cases.push((t + 0.004, 0.25 * gain));
        }
        // Key release, softer and a little later.
        keys.push((t + uniform(rng, 0.05, 0.09), 0.3 * gain));
        t += -(1.0 - uniform(rng, 0.0, 0.999)).ln() / rate + 0.03;
    }
    strike_all(&mut out, rng, &key, &key_modes, &keys);
    strike_all(&mut out, rng, &case, &case_modes, &cases);
    strike_all(&mut out, rng, &space, &space_modes, &spaces);
    out
}

/// Footsteps at a walking pace: a heel strike (the floor's modes plus the heel's contact click)
/// then the sole, 60–80 ms later, with a scuff of friction noise (1–8 kHz) — on a wooden floor in
/// sneakers, on tiles in hard shoes, on carpet, and in heels on stone (a sharp click to 12 kHz).
pub fn footsteps(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let pace = uniform(rng, 1.6, 2.2);
    let steps = (uniform(rng, 3.0, 5.0) * pace).round().max(2.0) as usize;
    let len = steps as f32 / pace;
    let mut out = vec![0.0; samples(len)];
    let (floor, scuff_share) = match variant % 4 {
        0 => (
            Surface {
                modes_hz: (70.0, 2500.0),
                num_modes: 14,
                q: 18.0,
                contact_s: 1.0e-3,
                click_hz: (800.0, 7000.0),
                click_decay_s: 1.5e-3,
                click_share: 0.25,
            },
            0.2,
        ),
        1 => (
            Surface {
                modes_hz: (150.0, 4000.0),
                num_modes: 14,
                q: 30.0,
                contact_s: 0.3e-3,
                click_hz: (1000.0, 10_000.0),
                click_decay_s: 1.0e-3,
                click_share: 0.45,
            },
            0.1,
        ),
        2 => (
            Surface {
                modes_hz: (50.0, 800.0),
                num_modes: 10,
                q: 8.0,
                contact_s: 3.0e-3,
                click_hz: (300.0, 4000.0),
                click_decay_s: 3.0e-3,
                click_share: 0.15,
            },
            0.3,
        ),
        _ => (
            Surface {
                modes_hz: (300.0, 6000.0),
                num_modes: 14,
                q: 40.0,
                contact_s: 0.15e-3,
                click_hz: (1500.0, 12_000.0),
                click_decay_s: 0.7e-3,
                click_share: 0.55,
            },
            0.05,
        ),
    };
    let modes = modes_of(rng, &floor);
    // The scuff: 80 ms of sole-on-floor friction noise.
    let scuff = click_gain(&modes, floor.contact_s, 0.02, scuff_share);
    let mut strikes = Vec::new();
    for k in 0..steps {
        let at = (0.02 + k as f32 / pace + uniform(rng, -0.02, 0.02)).max(0.0);
        let gain = uniform(rng, 0.7, 1.0);
        let sole = at + uniform(rng, 0.06, 0.08);
        strikes.push((at, gain));
        strikes.push((sole, 0.5 * gain));
        add_click(&mut out, rng, sole, 0.02, 1000.0, 8000.0, scuff * gain);
    }
    strike_all(&mut out, rng, &floor, &modes, &strikes);
    out
}
