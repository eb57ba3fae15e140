"""dmtf: Dynamic Multi-Target Fusion for audio-visual navigation, trained with PPO on avsim."""

__all__: list[str] = []
