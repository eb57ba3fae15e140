//! SoundSpaces 1.0 data: real Replica / Matterport3D scenes with their precomputed binaural RIRs,
//! read from (and written in) the layout of `facebookresearch/sound-spaces`
//! (`docs/ARCHITECTURE.md`, "SoundSpaces data"). With `EnvConfig::data_root` set, the task layer
//! takes scenes, graph, episodes, sounds and RIRs from here instead of procedural scenes and our
//! acoustics; the task semantics stay the same.
//!
//! The layout under `data_root` (SoundSpaces' `data/` folder), one function each in [`Layout`]:
//!
//! ```text
//! binaural_rirs/<dataset>/<scene>/<azimuth>/<receiver>_<source>.wav   stereo, 44.1 / 16 kHz
//! metadata/<dataset>/<scene>/points.txt, graph.pkl                    nodes (mesh frame), edges
//! datasets/audionav/<dataset>/v1/<split>/<split>.json.gz              episodes (+ content/<scene>.json.gz)
//! sounds/1s_all/<sound>.wav                                           source sounds
//! scene_datasets/replica/<scene>/habitat/mesh_semantic.ply            meshes (mp3d: <scene>/<scene>.glb)
//! ```

pub mod data;
pub mod episodes;
pub mod export;
pub mod graph;
pub mod pickle;
pub mod points;
pub mod rirs;

use crate::error::{Error, Result};
use crate::math::Vec3;
use crate::nav::Heading;
use std::path::{Path, PathBuf};

/// The two SoundSpaces 1.0 datasets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Dataset {
    /// Replica: 18 apartments and offices, 0.5 m grid, RIRs at 44.1 kHz.
    Replica,
    /// Matterport3D: 85 houses, 1.0 m grid, RIRs at 16 kHz.
    Mp3d,
}

impl Dataset {
    /// The folder name SoundSpaces uses (`replica`, `mp3d`).
    pub fn name(self) -> &'static str {
        match self {
            Dataset::Replica => "replica",
            Dataset::Mp3d => "mp3d",
        }
    }

    /// Grid spacing, metres (SoundSpaces' `GRID_SIZE`).
    pub fn grid_spacing_m(self) -> f32 {
        match self {
            Dataset::Replica => 0.5,
            Dataset::Mp3d => 1.0,
        }
    }

    /// Sample rate of the dataset's binaural RIRs, Hz (SoundSpaces' `RIR_SAMPLING_RATE`).
    pub fn rir_sample_rate_hz(self) -> u32 {
        match self {
            Dataset::Replica => 44_100,
            Dataset::Mp3d => 16_000,
        }
    }

    /// Height of the points in `points.txt` above the floor, metres: `load_metadata` in
    /// SoundSpaces' `soundspaces/utils.py` subtracts it to get the floor point of a node.
    pub fn points_height_m(self) -> f64 {
        match self {
            Dataset::Replica => 1.552_890_7,
            Dataset::Mp3d => 1.5,
        }
    }

    /// The mesh of `scene`, relative to `scene_datasets/<dataset>/`.
    pub fn mesh_path(self, scene: &str) -> PathBuf {
        match self {
            Dataset::Replica => Path::new(scene).join("habitat").join("mesh_semantic.ply"),
            Dataset::Mp3d => Path::new(scene).join(format!("{scene}.glb")),
        }
    }
}

/// Where each file of a SoundSpaces data folder lives (see the module docs).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Layout {
    /// The data folder (SoundSpaces' `data/`).
    pub root: PathBuf,
    /// Which dataset's subfolders are read.
    pub dataset: Dataset,
}

/// The version folder of SoundSpaces' AudioNav episodes.
pub const EPISODES_VERSION: &str = "v1";

/// The folder of source sounds (one-second clips) under `sounds/`.
pub const SOUNDS_FOLDER: &str = "1s_all";

impl Layout {
    /// The layout of `dataset` under `root`.
    pub fn new(root: impl Into<PathBuf>, dataset: Dataset) -> Layout {
        Layout { root: root.into(), dataset }
    }

    /// `metadata/<dataset>/<scene>/`.
    pub fn metadata_dir(&self, scene: &str) -> PathBuf {
        self.root.join("metadata").join(self.dataset.name()).join(scene)
    }

    /// `metadata/<dataset>/<scene>/points.txt`.
    pub fn points_file(&self, scene: &str) -> PathBuf {
        self.metadata_dir(scene).join("points.txt")
    }

    /// `metadata/<dataset>/<scene>/graph.pkl`.
    pub fn graph_file(&self, scene: &str) -> PathBuf {
        self.metadata_dir(scene).join("graph.pkl")
    }

    /// `binaural_rirs/<dataset>/<scene>/`.
    pub fn rir_dir(&self, scene: &str) -> PathBuf {
        self.root.join("binaural_rirs").join(self.dataset.name()).join(scene)
    }

    /// The binaural RIR heard at node `receiver` facing `heading` from a source above node
    /// `source`: `binaural_rirs/<dataset>/<scene>/<azimuth>/<receiver>_<source>.wav`.
    pub fn rir_file(&self, scene: &str, receiver: i64, source: i64, heading: Heading) -> PathBuf {
        self.rir_dir(scene).join(azimuth_deg(heading).to_string()).join(format!("{receiver}_{source}.wav"))
    }

    /// `sounds/1s_all/`.
    pub fn sounds_dir(&self) -> PathBuf {
        self.root.join("sounds").join(SOUNDS_FOLDER)
    }

    /// `datasets/audionav/<dataset>/v1/<split>/`, e.g. `split = "train_telephone"`.
    pub fn episodes_dir(&self, split: &str) -> PathBuf {
        self.root.join("datasets").join("audionav").join(self.dataset.name()).join(EPISODES_VERSION).join(split)
    }

    /// `datasets/audionav/<dataset>/v1/<split>/<split>.json.gz`.
    pub fn episodes_file(&self, split: &str) -> PathBuf {
        self.episodes_dir(split).join(format!("{split}.json.gz"))
    }

    /// `datasets/audionav/<dataset>/v1/<split>/content/<scene>.json.gz`.
    pub fn content_file(&self, split: &str, scene: &str) -> PathBuf {
        self.episodes_dir(split).join("content").join(format!("{scene}.json.gz"))
    }

    /// `scene_datasets/<dataset>/`, the folder episodes' `scene_id`s are relative to.
    pub fn scenes_dir(&self) -> PathBuf {
        self.root.join("scene_datasets").join(self.dataset.name())
    }

    /// The mesh of `scene`.
    pub fn mesh_file(&self, scene: &str) -> PathBuf {
        self.scenes_dir().join(self.dataset.mesh_path(scene))
    }

    /// Errors naming the folder when `root` is not a SoundSpaces data folder of this dataset.
    pub fn check(&self) -> Result<()> {
        if !self.root.is_dir() {
            return Err(Error::invalid("data_root", self.root.display(), "is not a folder"));
        }
        for dir in [self.root.join("metadata").join(self.dataset.name()), self.rir_dir(""), self.sounds_dir()] {
            if !dir.is_dir() {
                return Err(Error::invalid(
                    "data_root",
                    self.root.display(),
                    format!("has no folder '{}' (expected SoundSpaces' data/ layout)", dir.display()),
                ));
            }
        }
        Ok(())
    }
}

/// The SoundSpaces split folder of an env split and sound setting: `train_telephone` for heard
/// sounds, `val_multiple` for the multiple-sound setting (SoundSpaces' `DATASET.SPLIT` names).
pub fn split_folder(split: crate::split::Split, heard: bool) -> String {
    format!("{}_{}", split.as_str(), if heard { "telephone" } else { "multiple" })
}

/// The azimuth folder of the RIRs heard facing `heading`, degrees: SoundSpaces'
/// `azimuth_angle = -rotation_angle mod 360`, where the rotation angle is our yaw (counter-
/// clockwise about +y from −z). Headings 0, 1, 2, 3 read folders 0, 270, 180, 90.
pub fn azimuth_deg(heading: Heading) -> u32 {
    (360 - 90 * heading.index() as u32) % 360
}

/// A point of `points.txt` (mesh frame: z up, metres, at the dataset's points height) as the
/// floor point of its node in our (= habitat's) frame: `(x, z − height, −y)`, as SoundSpaces'
/// `load_metadata`.
pub fn mesh_point_to_floor(dataset: Dataset, p: [f64; 3]) -> Vec3 {
    Vec3::new(p[0] as f32, (p[2] - dataset.points_height_m()) as f32, -p[1] as f32)
}

/// The inverse of [`mesh_point_to_floor`]: the `points.txt` row of a floor point.
pub fn floor_to_mesh_point(dataset: Dataset, floor: Vec3) -> [f64; 3] {
    [floor.x as f64, -(floor.z as f64), floor.y as f64 + dataset.points_height_m()]
}

/// How far an episode's start or goal position may lie from its node's point, metres per
/// coordinate: SoundSpaces matches them by their coordinates to 2 decimals (`position_encoding`).
pub const POSITION_TOLERANCE_M: f32 = 0.01;
