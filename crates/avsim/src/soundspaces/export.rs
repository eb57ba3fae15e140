//! Placeholder: writing procedural scenes in SoundSpaces' layout.
