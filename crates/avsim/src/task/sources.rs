//! Where a world's sounds and replayed episodes come from: the built-in bank (with the user's
//! `sound_dir`) and a `dataset` file for procedural scenes, or a SoundSpaces split.

use super::assets::parse_scene_name;
use super::config::{EnvConfig, SoundSetting};
use super::episode::Episode;
use crate::audio::SoundBank;
use crate::error::{Error, Result};
use crate::soundspaces::data::SoundSpacesData;
use crate::split::Split;

/// The sound bank, the sounds episodes draw from, and the dataset's episodes, for procedural
/// scenes: the built-in bank (plus `sound_dir`), the setting's sounds, the `dataset` file if any.
pub(super) fn procedural_sounds_and_dataset(
    config: &EnvConfig,
) -> Result<(SoundBank, Vec<String>, Option<Vec<Episode>>)> {
    let mut sound_bank = SoundBank::new();
    let user_sounds = match &config.sound_dir {
        Some(dir) => sound_bank.add_wav_dir(dir)?,
        None => Default::default(),
    };
    let sound_names: Vec<String> = match config.sounds {
        SoundSetting::Heard => vec!["telephone".to_string()],
        SoundSetting::Multiple => sound_bank
            .split(config.split)
            .into_iter()
            .filter(|name| sound_bank.info(name).is_ok_and(|info| info.category != "user"))
            .map(str::to_string)
            .collect(),
        SoundSetting::Files => {
            let index = Split::ALL.iter().position(|s| *s == config.split).unwrap_or(0);
            let names = user_sounds[index].clone();
            if names.is_empty() {
                let dir = config.sound_dir.as_deref().unwrap_or(std::path::Path::new("")).join(config.split.as_str());
                return Err(Error::invalid("sound_dir", dir.display(), "holds no .wav file for this split"));
            }
            names
        }
    };
    let dataset = match &config.dataset {
        Some(path) => Some(super::episode::load_dataset(path)?),
        None => None,
    };
    if let Some(episodes) = &dataset {
        for e in episodes {
            if sound_bank.info(&e.sound).is_err() {
                return Err(Error::invalid("dataset sound", &e.sound, "is not in the sound bank"));
            }
            parse_scene_name(&e.scene)?;
        }
    }
    Ok((sound_bank, sound_names, dataset))
}

/// The same for a SoundSpaces split: a bank of the split's sounds from `sounds/1s_all/` (their
/// own names, no built-in sound), and its episodes on our node indices. An episode whose start
/// or goal is not a node of its scene's graph is an error naming the file and the episode.
pub(super) fn soundspaces_episodes(data: &SoundSpacesData) -> Result<(SoundBank, Vec<String>, Option<Vec<Episode>>)> {
    let mut sound_bank = SoundBank::without_builtins();
    let mut sound_names: Vec<String> = data.episodes.iter().map(|e| e.sound.clone()).collect();
    sound_names.sort();
    sound_names.dedup();
    for name in &sound_names {
        sound_bank.add_wav(name, data.sound_file(name), Split::Train)?;
    }
    let mut episodes = Vec::with_capacity(data.episodes.len());
    for (k, e) in data.episodes.iter().enumerate() {
        let graph = data.graph(&e.scene)?;
        let node = |what: &str, p: [f64; 3]| {
            let position = crate::math::Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32);
            graph.node_at(position).ok_or_else(|| {
                let (file, i) = &e.origin;
                Error::format(
                    "SoundSpaces episodes",
                    file,
                    format!(
                        "episode {i} (episode_id {}): {what} {p:?} is not a node of '{}'",
                        e.episode_id,
                        data.layout.graph_file(&e.scene).display()
                    ),
                )
            })
        };
        episodes.push(Episode {
            episode_id: k as u64,
            scene: e.scene.clone(),
            start_node: node("start_position", e.start_position)?,
            start_heading: e.start_heading.index() as u8,
            goal_node: node("goals[0].position", e.goal_position)?,
            sound: e.sound.clone(),
            geodesic_distance_m: e.geodesic_distance_m as f32,
            oracle_action_count: e.num_action,
        });
    }
    Ok((sound_bank, sound_names, Some(episodes)))
}
