//! SoundSpaces' AudioNav episodes: gzipped JSON `{"episodes": [...]}`, one file per split
//! (`<split>/<split>.json.gz`) plus one per scene (`<split>/content/<scene>.json.gz`), read as
//! SoundSpaces' `AudioNavDataset` reads them (the split file, then every content file in name
//! order). Only the fields the task uses are read; others are ignored.

use super::{Dataset, Layout};
use crate::error::{Error, Result};
use crate::nav::Heading;
use serde::{Deserialize, Serialize};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// One SoundSpaces episode, in SoundSpaces' terms (positions in the habitat frame, metres).
#[derive(Clone, Debug, PartialEq)]
pub struct SoundSpacesEpisode {
    /// `episode_id` as written (a string in SoundSpaces' files).
    pub episode_id: String,
    /// The scene's folder name (`apartment_0`, `17DRP5sb8fy`), from `scene_id`.
    pub scene: String,
    /// `start_position`: the start node's point, metres.
    pub start_position: [f64; 3],
    /// The start heading, from `start_rotation`.
    pub start_heading: Heading,
    /// `goals[0].position`: the goal node's point, metres.
    pub goal_position: [f64; 3],
    /// `info.sound`: the source sound's file stem in `sounds/1s_all/`.
    pub sound: String,
    /// `info.geodesic_distance`, metres.
    pub geodesic_distance_m: f64,
    /// `info.num_action`: the oracle's action count, STOP included.
    pub num_action: u32,
    /// Where it was read: file and position in its `episodes` list (for error messages).
    pub origin: (PathBuf, usize),
}

#[derive(Deserialize)]
struct EpisodeFile {
    episodes: Vec<serde_json::Value>,
}

#[derive(Deserialize)]
struct RawEpisode {
    episode_id: serde_json::Value,
    scene_id: String,
    start_position: [f64; 3],
    start_rotation: [f64; 4],
    goals: Vec<RawGoal>,
    info: RawInfo,
}

#[derive(Deserialize, Serialize)]
struct RawGoal {
    position: [f64; 3],
}

#[derive(Deserialize)]
struct RawInfo {
    sound: String,
    geodesic_distance: f64,
    num_action: f64,
}

/// Reads every episode of SoundSpaces split `split` (e.g. `train_telephone`): the split file,
/// then `content/*.json.gz` in name order. Errors name the file and the episode's position.
pub fn read_split(layout: &Layout, split: &str) -> Result<Vec<SoundSpacesEpisode>> {
    let main = layout.episodes_file(split);
    if !main.is_file() {
        let dir = layout.episodes_dir(split);
        let parent = dir.parent().map(Path::to_path_buf).unwrap_or_default();
        let available: Vec<String> = std::fs::read_dir(&parent)
            .map(|rd| rd.filter_map(|e| e.ok()).map(|e| e.file_name().to_string_lossy().into_owned()).collect())
            .unwrap_or_default();
        return Err(Error::invalid(
            "split",
            split,
            format!("no episode file '{}' (splits there: {:?})", main.display(), sorted(available)),
        ));
    }
    let mut episodes = read_file(&main, layout.dataset)?;
    let content = layout.episodes_dir(split).join("content");
    if content.is_dir() {
        let mut files: Vec<PathBuf> = std::fs::read_dir(&content)
            .map_err(|e| Error::io(&content, e))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.to_string_lossy().ends_with(".json.gz"))
            .collect();
        files.sort();
        for file in files {
            episodes.extend(read_file(&file, layout.dataset)?);
        }
    }
    if episodes.is_empty() {
        return Err(Error::format("SoundSpaces episodes", main, "the split holds no episode"));
    }
    Ok(episodes)
}

fn sorted(mut v: Vec<String>) -> Vec<String> {
    v.sort();
    v
}

/// Reads one gzipped episode file.
pub fn read_file(path: &Path, dataset: Dataset) -> Result<Vec<SoundSpacesEpisode>> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut json = Vec::new();
    flate2::read::GzDecoder::new(std::io::BufReader::new(file))
        .read_to_end(&mut json)
        .map_err(|e| Error::format("SoundSpaces episodes", path, format!("not a readable gzip file: {e}")))?;
    parse_episodes(&json, path, dataset)
}

/// Parses the JSON of an episode file (read from `path`, which names it in errors).
pub fn parse_episodes(json: &[u8], path: &Path, dataset: Dataset) -> Result<Vec<SoundSpacesEpisode>> {
    let bad = |message: String| Error::format("SoundSpaces episodes", path, message);
    let file: EpisodeFile =
        serde_json::from_slice(json).map_err(|e| bad(format!("expected {{\"episodes\": [...]}}: {e}")))?;
    file.episodes
        .into_iter()
        .enumerate()
        .map(|(k, value)| {
            let at = |message: String| bad(format!("episode {k}: {message}"));
            let raw: RawEpisode = serde_json::from_value(value).map_err(|e| at(e.to_string()))?;
            let episode_id = match raw.episode_id {
                serde_json::Value::String(s) => s,
                other => other.to_string(),
            };
            let scene = scene_name(&raw.scene_id, dataset)
                .ok_or_else(|| at(format!("scene_id '{}' names no scene folder", raw.scene_id)))?;
            let start_heading = heading_of_rotation(raw.start_rotation).map_err(at)?;
            let goal = raw.goals.first().ok_or_else(|| at("goals is empty".into()))?;
            let finite = |p: &[f64]| p.iter().all(|v| v.is_finite());
            if !finite(&raw.start_position) || !finite(&goal.position) {
                return Err(at("a position is not finite".into()));
            }
            let num_action = raw.info.num_action;
            if !(num_action.fract() == 0.0 && (0.0..=u32::MAX as f64).contains(&num_action)) {
                return Err(at(format!("info.num_action {num_action} is not a count")));
            }
            if !(raw.info.geodesic_distance.is_finite() && raw.info.geodesic_distance >= 0.0) {
                return Err(at(format!("info.geodesic_distance {} is not a distance", raw.info.geodesic_distance)));
            }
            let sound = raw.info.sound.strip_suffix(".wav").unwrap_or(&raw.info.sound).to_string();
            Ok(SoundSpacesEpisode {
                episode_id,
                scene,
                start_position: raw.start_position,
                start_heading,
                goal_position: goal.position,
                sound,
                geodesic_distance_m: raw.info.geodesic_distance,
                num_action: num_action as u32,
                origin: (path.to_path_buf(), k),
            })
        })
        .collect()
}

/// The scene folder of a `scene_id` (`replica/apartment_0/habitat/mesh_semantic.ply`, with or
/// without a leading `data/scene_datasets/`): the component after the dataset's name, as
/// SoundSpaces' `current_scene_name` takes it.
pub fn scene_name(scene_id: &str, dataset: Dataset) -> Option<String> {
    let parts: Vec<&str> = scene_id.split('/').filter(|p| !p.is_empty() && *p != ".").collect();
    let after = match parts.iter().position(|p| *p == dataset.name()) {
        Some(i) => parts.get(i + 1),
        None => parts.first(),
    };
    after.filter(|p| !p.contains('.')).map(|p| p.to_string())
}

/// The `scene_id` SoundSpaces' episodes give `scene`: `<dataset>/<mesh path>`.
pub fn scene_id(dataset: Dataset, scene: &str) -> String {
    format!("{}/{}", dataset.name(), dataset.mesh_path(scene).to_string_lossy().replace('\\', "/"))
}

/// The heading of a habitat quaternion `[x, y, z, w]` as SoundSpaces reads it: the rotation
/// angle `θ = 2·atan2(|(x, y, z)|, w)` (`quat_to_angle_axis`, axis ignored) in whole degrees,
/// mod 360, which must be a multiple of 90.
pub fn heading_of_rotation(q: [f64; 4]) -> std::result::Result<Heading, String> {
    if !q.iter().all(|v| v.is_finite()) || q.iter().all(|v| *v == 0.0) {
        return Err(format!("start_rotation {q:?} is not a rotation"));
    }
    let v = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt();
    let degrees = (2.0 * v.atan2(q[3])).to_degrees().round().rem_euclid(360.0) as u32 % 360;
    if degrees % 90 != 0 {
        return Err(format!("start_rotation {q:?} turns {degrees}°, not a multiple of 90°"));
    }
    Ok(Heading::ALL[(degrees / 90) as usize])
}

/// The quaternion `[x, y, z, w]` of a heading: `yaw` about +y.
pub fn rotation_of_heading(heading: Heading) -> [f64; 4] {
    let half = (heading.yaw_deg() as f64).to_radians() / 2.0;
    [0.0, half.sin(), 0.0, half.cos()]
}

/// Writes `episodes` as SoundSpaces split `split`: an empty split file and one content file per
/// scene, as SoundSpaces' released splits are.
pub fn write_split(layout: &Layout, split: &str, episodes: &[SoundSpacesEpisode]) -> Result<()> {
    let dir = layout.episodes_dir(split).join("content");
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    write_file(&layout.episodes_file(split), layout.dataset, &[])?;
    let mut scenes: Vec<&str> = episodes.iter().map(|e| e.scene.as_str()).collect();
    scenes.sort_unstable();
    scenes.dedup();
    for scene in scenes {
        let of_scene: Vec<SoundSpacesEpisode> = episodes.iter().filter(|e| e.scene == scene).cloned().collect();
        write_file(&layout.content_file(split, scene), layout.dataset, &of_scene)?;
    }
    Ok(())
}

/// Writes one gzipped episode file with the fields SoundSpaces' dataset and task read.
pub fn write_file(path: &Path, dataset: Dataset, episodes: &[SoundSpacesEpisode]) -> Result<()> {
    let records: Vec<serde_json::Value> = episodes
        .iter()
        .map(|e| {
            serde_json::json!({
                "episode_id": e.episode_id,
                "scene_id": scene_id(dataset, &e.scene),
                "start_position": e.start_position,
                "start_rotation": rotation_of_heading(e.start_heading),
                "info": {
                    "geodesic_distance": e.geodesic_distance_m,
                    "num_action": e.num_action,
                    "sound": e.sound,
                },
                "goals": [{"position": e.goal_position, "radius": 1e-5}],
                "shortest_paths": null,
                "start_room": null,
            })
        })
        .collect();
    let json = serde_json::to_vec(&serde_json::json!({ "episodes": records }))
        .map_err(|e| Error::format("SoundSpaces episodes", path, e.to_string()))?;
    let file = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
    let mut gz = flate2::write::GzEncoder::new(std::io::BufWriter::new(file), flate2::Compression::default());
    gz.write_all(&json).map_err(|e| Error::io(path, e))?;
    gz.finish().and_then(|mut w| w.flush()).map_err(|e| Error::io(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotations_read_as_soundspaces_reads_them() {
        for heading in Heading::ALL {
            assert_eq!(heading_of_rotation(rotation_of_heading(heading)), Ok(heading));
        }
        // habitat writes yaw 180 as [0, 1, 0, 6e-17]; SoundSpaces ignores the axis sign.
        assert_eq!(heading_of_rotation([0.0, 1.0, 0.0, 6.1e-17]), Ok(Heading::ALL[2]));
        assert_eq!(
            heading_of_rotation([0.0, -std::f64::consts::FRAC_1_SQRT_2, 0.0, std::f64::consts::FRAC_1_SQRT_2]),
            Ok(Heading::ALL[1])
        );
        assert!(heading_of_rotation([0.0, 0.3826834, 0.0, 0.9238795]).unwrap_err().contains("45°"));
        assert!(heading_of_rotation([0.0; 4]).is_err());
    }

    #[test]
    fn scene_ids_name_their_folder() {
        assert_eq!(
            scene_name("replica/apartment_0/habitat/mesh_semantic.ply", Dataset::Replica).as_deref(),
            Some("apartment_0")
        );
        assert_eq!(
            scene_name("data/scene_datasets/mp3d/17DRP5sb8fy/17DRP5sb8fy.glb", Dataset::Mp3d).as_deref(),
            Some("17DRP5sb8fy")
        );
        assert_eq!(scene_name("mesh.ply", Dataset::Replica), None);
        assert_eq!(scene_name(&scene_id(Dataset::Mp3d, "x1"), Dataset::Mp3d).as_deref(), Some("x1"));
    }

    #[test]
    fn malformed_episodes_name_their_position() {
        let path = Path::new("train.json.gz");
        let e = parse_episodes(b"[1, 2]", path, Dataset::Replica).unwrap_err().to_string();
        assert!(e.contains("train.json.gz") && e.contains("episodes"), "{e}");
        let json = br#"{"episodes": [{"episode_id": "0", "scene_id": "replica/a/habitat/mesh_semantic.ply",
            "start_position": [0, 0, 0], "start_rotation": [0, 0, 0, 1], "goals": [],
            "info": {"sound": "x", "geodesic_distance": 1, "num_action": 3}}]}"#;
        let e = parse_episodes(json, path, Dataset::Replica).unwrap_err().to_string();
        assert!(e.contains("episode 0") && e.contains("goals is empty"), "{e}");
    }
}
