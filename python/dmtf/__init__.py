"""dmtf: Dynamic Multi-Target Fusion for audio-visual navigation, trained with PPO on avsim.

Modules (one concept each):

- :mod:`dmtf.config` — typed config dataclasses, presets, TOML/JSON files, ``--set`` overrides.
- :mod:`dmtf.envs` — ``make_vector_env(cfg)``, the one place that builds the Gymnasium vector env.
- :mod:`dmtf.models` — AV-Nav encoders, fusion baselines, DMTF, the recurrent actor-critic, ``VARIANTS``.
- :mod:`dmtf.rollout` — preallocated rollout storage and GAE; :mod:`dmtf.ppo` — the PPO loss and update.
- :mod:`dmtf.trainer` — the training loop; :mod:`dmtf.train` — ``python -m dmtf.train``.
- :mod:`dmtf.checkpoint` — atomic, ``weights_only``-loadable checkpoints.
- :mod:`dmtf.agents` — baseline agents; :mod:`dmtf.evaluate` — ``python -m dmtf.evaluate``.
- :mod:`dmtf.distributed` — DD-PPO helpers on ``torch.distributed``.

Importing ``dmtf`` does not import torch or avsim; the submodules do.
"""

__all__: list[str] = []
