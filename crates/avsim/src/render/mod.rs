//! Depth and RGB rendering by raycasting through a pinhole camera.
