//! Surface materials: how a triangle looks (albedo, procedural pattern) and how it sounds
//! (absorption per octave band, scattering).
//!
//! Absorption coefficients are random-incidence values from published tables (Vorländer,
//! *Auralization*, appendix; Cox & D'Antonio, *Acoustic Absorbers and Diffusers*), the
//! 4 kHz value repeated at 8 kHz where the table stops.

/// Number of octave bands carried by acoustic quantities.
pub const NUM_BANDS: usize = 7;

/// Centre frequencies of the octave bands, in Hz.
pub const BAND_CENTERS_HZ: [f32; NUM_BANDS] = [125.0, 250.0, 500.0, 1000.0, 2000.0, 4000.0, 8000.0];

/// Index of the 1 kHz band in [`BAND_CENTERS_HZ`], where room-acoustics figures (RT60, DRR) are
/// usually quoted.
pub const BAND_1KHZ: usize = 3;

const _: () = assert!(BAND_CENTERS_HZ[BAND_1KHZ] == 1000.0);

/// A procedural texture that modulates albedo on procedural scenes so surfaces are distinct.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum SurfacePattern {
    /// Uniform colour.
    Plain,
    /// Square checker of the given cell size in metres (tiles).
    Checker {
        /// Cell edge length in metres.
        cell_m: f32,
    },
    /// Parallel planks along x or z of the given width in metres (wood floors).
    Planks {
        /// Plank width in metres.
        width_m: f32,
    },
    /// Horizontal stripes of the given period in metres (wallpaper).
    Stripes {
        /// Stripe period in metres.
        period_m: f32,
    },
    /// Value noise of the given feature size in metres (carpet, fabric, plaster).
    Noise {
        /// Feature size in metres.
        scale_m: f32,
    },
}

/// A surface material: visual and acoustic properties.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Material {
    /// Human-readable name, e.g. `"carpet"`.
    pub name: String,
    /// Diffuse albedo, linear RGB in [0, 1].
    pub albedo: [f32; 3],
    /// Procedural pattern modulating the albedo.
    pub pattern: SurfacePattern,
    /// Energy absorption coefficient per octave band ([`BAND_CENTERS_HZ`]), each in [0, 1].
    pub absorption: [f32; NUM_BANDS],
    /// Scattering coefficient in [0, 1]: share of reflected energy that is diffuse.
    pub scattering: f32,
}

/// The materials avsim knows by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[allow(missing_docs)]
pub enum MaterialKind {
    Carpet,
    WoodFloor,
    Tile,
    Plaster,
    PaintedGypsum,
    Brick,
    Glass,
    Curtain,
    Concrete,
    Upholstery,
    WoodFurniture,
    AcousticTile,
}

impl MaterialKind {
    /// Every kind, in declaration order.
    pub const ALL: [MaterialKind; 12] = [
        MaterialKind::Carpet,
        MaterialKind::WoodFloor,
        MaterialKind::Tile,
        MaterialKind::Plaster,
        MaterialKind::PaintedGypsum,
        MaterialKind::Brick,
        MaterialKind::Glass,
        MaterialKind::Curtain,
        MaterialKind::Concrete,
        MaterialKind::Upholstery,
        MaterialKind::WoodFurniture,
        MaterialKind::AcousticTile,
    ];

    /// The material's published properties.
    pub fn material(self) -> Material {
        use SurfacePattern::*;
        let (name, albedo, pattern, absorption, scattering) = match self {
            // Heavy carpet on concrete.
            MaterialKind::Carpet => (
                "carpet",
                [0.45, 0.30, 0.25],
                Noise { scale_m: 0.05 },
                [0.02, 0.06, 0.14, 0.37, 0.60, 0.65, 0.65],
                0.30,
            ),
            // Wooden floor on joists.
            MaterialKind::WoodFloor => (
                "wood_floor",
                [0.55, 0.38, 0.22],
                Planks { width_m: 0.15 },
                [0.15, 0.11, 0.10, 0.07, 0.06, 0.07, 0.07],
                0.10,
            ),
            // Glazed ceramic tile.
            MaterialKind::Tile => {
                ("tile", [0.80, 0.80, 0.78], Checker { cell_m: 0.30 }, [0.01, 0.01, 0.01, 0.01, 0.02, 0.02, 0.02], 0.05)
            }
            // Smooth plaster on brick.
            MaterialKind::Plaster => (
                "plaster",
                [0.85, 0.83, 0.78],
                Noise { scale_m: 0.5 },
                [0.013, 0.015, 0.02, 0.03, 0.04, 0.05, 0.05],
                0.10,
            ),
            // Painted gypsum board on studs (resonant at low frequency).
            MaterialKind::PaintedGypsum => (
                "painted_gypsum",
                [0.75, 0.78, 0.82],
                Stripes { period_m: 0.20 },
                [0.29, 0.10, 0.05, 0.04, 0.07, 0.09, 0.09],
                0.10,
            ),
            // Unglazed brick.
            MaterialKind::Brick => (
                "brick",
                [0.60, 0.28, 0.20],
                Checker { cell_m: 0.12 },
                [0.03, 0.03, 0.03, 0.04, 0.05, 0.07, 0.07],
                0.20,
            ),
            // Ordinary window glass.
            MaterialKind::Glass => {
                ("glass", [0.70, 0.80, 0.85], Plain, [0.35, 0.25, 0.18, 0.12, 0.07, 0.04, 0.04], 0.05)
            }
            // Heavy velour curtain, draped.
            MaterialKind::Curtain => (
                "curtain",
                [0.50, 0.15, 0.18],
                Stripes { period_m: 0.10 },
                [0.14, 0.35, 0.55, 0.72, 0.70, 0.65, 0.65],
                0.40,
            ),
            // Unpainted poured concrete.
            MaterialKind::Concrete => (
                "concrete",
                [0.55, 0.55, 0.55],
                Noise { scale_m: 0.2 },
                [0.01, 0.01, 0.02, 0.02, 0.02, 0.02, 0.02],
                0.10,
            ),
            // Upholstered seating (fabric over foam).
            MaterialKind::Upholstery => (
                "upholstery",
                [0.25, 0.35, 0.55],
                Noise { scale_m: 0.03 },
                [0.19, 0.37, 0.56, 0.67, 0.61, 0.59, 0.59],
                0.50,
            ),
            // Solid wood / plywood furniture.
            MaterialKind::WoodFurniture => (
                "wood_furniture",
                [0.45, 0.30, 0.18],
                Planks { width_m: 0.08 },
                [0.28, 0.22, 0.17, 0.09, 0.10, 0.11, 0.11],
                0.30,
            ),
            // Suspended mineral-fibre ceiling tile.
            MaterialKind::AcousticTile => (
                "acoustic_tile",
                [0.90, 0.90, 0.88],
                Checker { cell_m: 0.60 },
                [0.70, 0.66, 0.72, 0.92, 0.88, 0.75, 0.75],
                0.20,
            ),
        };
        Material { name: name.to_string(), albedo, pattern, absorption, scattering }
    }

    /// Looks a kind up by its material name (`"carpet"`, `"wood_floor"`, …).
    pub fn from_name(name: &str) -> Option<MaterialKind> {
        MaterialKind::ALL.into_iter().find(|k| k.material().name == name)
    }
}

impl Material {
    /// A material for meshes loaded from files: the given colour, painted-plaster acoustics
    /// (a neutral choice when the file says nothing about acoustics).
    pub fn from_color(name: impl Into<String>, albedo: [f32; 3]) -> Material {
        let base = MaterialKind::Plaster.material();
        Material { name: name.into(), albedo, pattern: SurfacePattern::Plain, ..base }
    }

    /// A material with one absorption coefficient per band and no visual pattern,
    /// for validation rooms (shoeboxes).
    pub fn with_absorption(name: impl Into<String>, absorption: [f32; NUM_BANDS], scattering: f32) -> Material {
        Material { name: name.into(), albedo: [0.8, 0.8, 0.8], pattern: SurfacePattern::Plain, absorption, scattering }
    }
}
