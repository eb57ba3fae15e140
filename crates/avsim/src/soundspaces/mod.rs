//! SoundSpaces 1.0 data: real Replica / Matterport3D scenes with their precomputed binaural RIRs,
//! read from (and written in) the layout of `facebookresearch/sound-spaces` (`docs/ARCHITECTURE.md`,
//! "SoundSpaces data"). The task layer uses it instead of procedural scenes and our acoustics when
//! `EnvConfig::data_root` is set.

pub mod pickle;
