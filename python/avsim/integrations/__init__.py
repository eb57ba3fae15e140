"""Adapters from avsim's Gymnasium environments to other learners' APIs, each importable on its own
(the learner it adapts to is an optional dependency, imported only by its module):

- :mod:`avsim.integrations.sb3`: Stable-Baselines3 ``VecEnv`` over the native vector env.
- :mod:`avsim.integrations.torchrl`: TorchRL environments, single and batched.
- :mod:`avsim.integrations.cleanrl`: raw Gymnasium vector loops (CleanRL style): the vector env in
  the autoreset mode such loops expect, and the statistics of the episodes that ended.
"""
