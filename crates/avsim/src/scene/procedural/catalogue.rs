//! The furniture catalogue: each piece a few solid boxes in its own frame, with size ranges, whether
//! it stands against a wall, and which pieces each kind of room tries to hold.

use crate::geometry::MaterialKind;
use crate::geometry::MaterialKind::*;
use crate::scene::RoomKind;
use Placement::*;

/// A box in an item's own frame: `u` along the wall in `[0, width]`, `v` away from the wall in
/// `[0, depth]`, `y` up from the floor. Metres.
pub(super) struct LocalBox {
    pub(super) u: [f32; 2],
    pub(super) v: [f32; 2],
    pub(super) y: [f32; 2],
    pub(super) material: MaterialKind,
}

#[derive(Clone, Copy, PartialEq)]
pub(super) enum Placement {
    AgainstWall,
    FreeStanding,
}

/// A catalogue entry: size ranges (metres) and how it is built.
pub(super) struct Item {
    pub(super) width: [f32; 2],
    pub(super) depth: [f32; 2],
    pub(super) placement: Placement,
    pub(super) build: fn(w: f32, d: f32, ceiling: f32) -> Vec<LocalBox>,
}

fn solid(w: f32, d: f32, h: f32, material: MaterialKind) -> Vec<LocalBox> {
    vec![LocalBox { u: [0.0, w], v: [0.0, d], y: [0.0, h], material }]
}

const BED: Item = Item {
    width: [1.4, 1.8],
    depth: [1.95, 2.1],
    placement: AgainstWall,
    build: |w, d, _| {
        vec![
            LocalBox { u: [0.0, w], v: [0.06, d], y: [0.0, 0.5], material: Upholstery },
            LocalBox { u: [0.0, w], v: [0.0, 0.06], y: [0.0, 1.0], material: WoodFurniture },
        ]
    },
};
const WARDROBE: Item = Item {
    width: [1.0, 2.0],
    depth: [0.55, 0.65],
    placement: AgainstWall,
    build: |w, d, c| solid(w, d, (c - 0.2).min(2.0), WoodFurniture),
};
const NIGHTSTAND: Item = Item {
    width: [0.4, 0.5],
    depth: [0.35, 0.45],
    placement: AgainstWall,
    build: |w, d, _| solid(w, d, 0.55, WoodFurniture),
};
const DESK: Item = Item {
    width: [1.1, 1.6],
    depth: [0.6, 0.7],
    placement: AgainstWall,
    build: |w, d, _| {
        vec![
            LocalBox { u: [0.0, w], v: [0.0, d], y: [0.72, 0.76], material: WoodFurniture },
            LocalBox { u: [0.0, 0.04], v: [0.0, d], y: [0.0, 0.72], material: WoodFurniture },
            LocalBox { u: [w - 0.04, w], v: [0.0, d], y: [0.0, 0.72], material: WoodFurniture },
            LocalBox { u: [0.04, w - 0.04], v: [0.0, 0.03], y: [0.3, 0.72], material: WoodFurniture },
        ]
    },
};
const SOFA: Item = Item {
    width: [1.8, 2.4],
    depth: [0.85, 0.95],
    placement: AgainstWall,
    build: |w, d, _| {
        vec![
            LocalBox { u: [0.0, w], v: [0.0, 0.2], y: [0.0, 0.85], material: Upholstery },
            LocalBox { u: [0.15, w - 0.15], v: [0.2, d], y: [0.0, 0.45], material: Upholstery },
            LocalBox { u: [0.0, 0.15], v: [0.2, d], y: [0.0, 0.62], material: Upholstery },
            LocalBox { u: [w - 0.15, w], v: [0.2, d], y: [0.0, 0.62], material: Upholstery },
        ]
    },
};
const ARMCHAIR: Item = Item {
    width: [0.75, 0.9],
    depth: [0.75, 0.85],
    placement: AgainstWall,
    build: |w, d, _| {
        vec![
            LocalBox { u: [0.0, w], v: [0.0, 0.18], y: [0.0, 0.85], material: Upholstery },
            LocalBox { u: [0.0, w], v: [0.18, d], y: [0.0, 0.45], material: Upholstery },
        ]
    },
};
const SHELF: Item = Item {
    width: [0.8, 1.6],
    depth: [0.3, 0.4],
    placement: AgainstWall,
    build: |w, d, c| solid(w, d, (c - 0.3).min(1.9), WoodFurniture),
};
const TV_STAND: Item = Item {
    width: [1.2, 1.8],
    depth: [0.4, 0.5],
    placement: AgainstWall,
    build: |w, d, _| solid(w, d, 0.5, WoodFurniture),
};
const CURTAIN: Item = Item {
    width: [1.2, 2.4],
    depth: [0.06, 0.1],
    placement: AgainstWall,
    build: |w, d, c| solid(w, d, c - 0.15, Curtain),
};
const COUNTER: Item = Item {
    width: [1.8, 3.2],
    depth: [0.6, 0.65],
    placement: AgainstWall,
    build: |w, d, _| {
        vec![
            LocalBox { u: [0.0, w], v: [0.0, d - 0.02], y: [0.0, 0.86], material: WoodFurniture },
            LocalBox { u: [0.0, w], v: [0.0, d], y: [0.86, 0.9], material: Concrete },
        ]
    },
};
const FRIDGE: Item = Item {
    width: [0.6, 0.75],
    depth: [0.65, 0.7],
    placement: AgainstWall,
    build: |w, d, _| solid(w, d, 1.8, Concrete),
};
const DINING_TABLE: Item = Item {
    width: [1.2, 1.8],
    depth: [0.8, 1.0],
    placement: FreeStanding,
    build: |w, d, _| {
        vec![
            LocalBox { u: [0.0, w], v: [0.0, d], y: [0.72, 0.76], material: WoodFurniture },
            LocalBox { u: [0.3, w - 0.3], v: [0.25, d - 0.25], y: [0.0, 0.72], material: WoodFurniture },
        ]
    },
};
const COFFEE_TABLE: Item = Item {
    width: [0.9, 1.2],
    depth: [0.5, 0.7],
    placement: FreeStanding,
    build: |w, d, _| solid(w, d, 0.45, WoodFurniture),
};
const BATHTUB: Item =
    Item { width: [1.5, 1.7], depth: [0.7, 0.8], placement: AgainstWall, build: |w, d, _| solid(w, d, 0.55, Tile) };
const TOILET: Item = Item {
    width: [0.38, 0.42],
    depth: [0.6, 0.7],
    placement: AgainstWall,
    build: |w, d, _| {
        vec![
            LocalBox { u: [0.0, w], v: [0.0, 0.18], y: [0.0, 0.8], material: Tile },
            LocalBox { u: [0.0, w], v: [0.18, d], y: [0.0, 0.42], material: Tile },
        ]
    },
};
const SINK: Item = Item {
    width: [0.6, 0.9],
    depth: [0.45, 0.5],
    placement: AgainstWall,
    build: |w, d, _| {
        vec![
            LocalBox { u: [0.0, w], v: [0.0, d - 0.02], y: [0.0, 0.85], material: WoodFurniture },
            LocalBox { u: [0.0, w], v: [0.0, d], y: [0.85, 0.88], material: Tile },
        ]
    },
};
const SIDEBOARD: Item = Item {
    width: [1.4, 1.8],
    depth: [0.45, 0.5],
    placement: AgainstWall,
    build: |w, d, _| solid(w, d, 0.85, WoodFurniture),
};
const CABINET: Item = Item {
    width: [0.45, 0.55],
    depth: [0.55, 0.65],
    placement: AgainstWall,
    build: |w, d, _| solid(w, d, 1.3, WoodFurniture),
};
const CONSOLE: Item = Item {
    width: [0.9, 1.2],
    depth: [0.3, 0.35],
    placement: AgainstWall,
    build: |w, d, _| solid(w, d, 0.85, WoodFurniture),
};

/// The items a room of `kind` tries to hold, in placement order.
pub(super) fn items_for(kind: RoomKind) -> &'static [Item] {
    match kind {
        RoomKind::LivingRoom => &[SOFA, TV_STAND, SHELF, ARMCHAIR, COFFEE_TABLE, CURTAIN],
        RoomKind::Bedroom => &[BED, WARDROBE, NIGHTSTAND, DESK, CURTAIN],
        RoomKind::Kitchen => &[COUNTER, FRIDGE, COUNTER, DINING_TABLE],
        RoomKind::Bathroom => &[BATHTUB, TOILET, SINK],
        RoomKind::Office => &[DESK, SHELF, SHELF, CABINET, ARMCHAIR],
        RoomKind::DiningRoom => &[DINING_TABLE, SIDEBOARD, SHELF, CURTAIN],
        RoomKind::Hallway => &[CONSOLE, SHELF],
        RoomKind::Empty => &[],
    }
}
