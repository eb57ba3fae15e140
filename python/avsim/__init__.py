"""avsim: audio-visual navigation simulator.

The simulation runs in Rust (``avsim._native``); this package holds the Python surface only:
the native classes re-exported, Gymnasium environments, and visualisation.
"""

from avsim._native import Scene, __version__

__all__ = ["Scene", "__version__"]
