"""avsim: audio-visual navigation simulator.

The simulation runs in Rust (``avsim._native``); this package holds the Python surface only:
the native classes and functions re-exported, Gymnasium environments, and visualisation.
"""

from avsim import _native
from avsim._native import *  # noqa: F403  (the native module's __all__ lists its public names)

__version__: str = _native.__version__
__all__ = [*_native.__all__]
