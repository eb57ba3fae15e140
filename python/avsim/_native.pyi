"""Type stubs of the native module ``avsim._native`` (written by hand, checked by tests)."""

import numpy as _np
import numpy.typing as _npt

__version__: str

class Scene:
    """A 3D indoor scene (metres, y up)."""

    @staticmethod
    def shoebox(size: tuple[float, float, float], absorption: list[float]) -> Scene: ...
    @property
    def num_triangles(self) -> int: ...
    @property
    def name(self) -> str: ...
    @property
    def bounds(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]: ...

# --- acoustics -------------------------------------------------------------------------------


def binaural_rir(
    scene: Scene,
    source: tuple[float, float, float],
    receiver: tuple[float, float, float],
    yaw: float,
    sample_rate: int = 16000,
    quality: str = "accurate",
) -> _npt.NDArray[_np.float32]:
    """Binaural RIR (2, L) float32, channel 0 the left ear, for a listener at `receiver` (ear
    height, metres) facing `yaw` degrees (0 faces −z, 90 faces −x); quality "accurate" or "fast"."""
    ...

def _acoustic_field_stats(
    scene: Scene,
    source: tuple[float, float, float],
    receivers: list[tuple[float, float, float]],
    quality: str = "fast",
    num_rays: int | None = None,
    yaws: list[float] = ...,
    sample_rate: int = 16000,
    seed: int | None = None,
    rt60_receivers: int = 0,
) -> dict[str, object]: ...
