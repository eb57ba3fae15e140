//! What each room is used for, and the materials that follow from it.

use super::floorplan::FloorPlan;
use crate::geometry::MaterialKind;
use crate::scene::RoomKind;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// Floor and ceiling finish of a room kind.
pub(crate) struct RoomFinish {
    pub floor: MaterialKind,
    pub ceiling: MaterialKind,
}

/// The finish a room of `kind` gets, as furnished homes have them: carpet (wall-to-wall or a large
/// rug) in living rooms, bedrooms and offices, wood in dining rooms and hallways, tiles in wet
/// rooms; suspended mineral-fibre (acoustic) ceilings in living rooms, kitchens, dining rooms,
/// hallways and offices, plasterboard (painted gypsum) in bedrooms, plaster in bathrooms. With
/// the furniture's sofas, beds and curtains, replica homes then decay at 1 kHz in ≈ 0.3–0.9 s
/// (median T30 ≈ 0.6 s, `tests/acoustics_homes.rs`) like furnished apartments, where hard
/// floors and plaster ceilings everywhere gave ≈ 1.1 s (1.6 s in some homes).
pub(crate) fn finish(kind: RoomKind) -> RoomFinish {
    use MaterialKind::*;
    let (floor, ceiling) = match kind {
        RoomKind::LivingRoom => (Carpet, AcousticTile),
        RoomKind::Bedroom => (Carpet, PaintedGypsum),
        RoomKind::DiningRoom | RoomKind::Hallway => (WoodFloor, AcousticTile),
        RoomKind::Kitchen => (Tile, AcousticTile),
        RoomKind::Bathroom => (Tile, Plaster),
        RoomKind::Office => (Carpet, AcousticTile),
        RoomKind::Empty => (Concrete, Plaster),
    };
    RoomFinish { floor, ceiling }
}

/// Assigns a kind to every room of the plan: hallway strips stay hallways, the largest other
/// room is the living room, then (with three or more rooms) a kitchen and the smallest room a
/// bathroom; the rest are bedrooms, offices, dining rooms and (in large homes) more bathrooms.
pub(crate) fn assign_kinds(rng: &mut ChaCha8Rng, plan: &FloorPlan) -> Vec<RoomKind> {
    let n = plan.cells.len();
    let mut kinds = vec![RoomKind::Bedroom; n];
    let mut order: Vec<usize> = (0..n).filter(|&i| !plan.hallway[i]).collect();
    for (i, kind) in kinds.iter_mut().enumerate() {
        if plan.hallway[i] {
            *kind = RoomKind::Hallway;
        }
    }
    // Largest first; ties by index, so the order is deterministic.
    order.sort_by(|&a, &b| plan.cells[b].area().cmp(&plan.cells[a].area()).then(a.cmp(&b)));
    let Some((&largest, rest)) = order.split_first() else { return kinds };
    kinds[largest] = RoomKind::LivingRoom;
    let mut rest: Vec<usize> = rest.to_vec();
    if rest.len() >= 2 {
        kinds[rest.remove(0)] = RoomKind::Kitchen;
        if let Some(smallest) = rest.pop() {
            kinds[smallest] = RoomKind::Bathroom;
        }
    }
    let many = rest.len() >= 6;
    for i in rest {
        let roll = rng.random_range(0..10u32);
        kinds[i] = match roll {
            0..=4 => RoomKind::Bedroom,
            5..=6 => RoomKind::Office,
            7 => RoomKind::DiningRoom,
            _ if many => RoomKind::Bathroom,
            _ => RoomKind::Bedroom,
        };
    }
    kinds
}

impl RoomKind {
    /// The kind's name as written in configs and reports (`"living_room"`, `"bathroom"`, …).
    pub fn name(self) -> &'static str {
        match self {
            RoomKind::LivingRoom => "living_room",
            RoomKind::Bedroom => "bedroom",
            RoomKind::Kitchen => "kitchen",
            RoomKind::Bathroom => "bathroom",
            RoomKind::Hallway => "hallway",
            RoomKind::Office => "office",
            RoomKind::DiningRoom => "dining_room",
            RoomKind::Empty => "empty",
        }
    }
}
