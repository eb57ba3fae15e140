"""Type stubs of the native module ``avsim._native`` (written by hand, checked by tests)."""

import numpy as np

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
    def render(
        self,
        position: tuple[float, float, float],
        yaw: float,
        width: int = 128,
        height: int = 128,
        hfov: float = 90.0,
    ) -> dict[str, np.ndarray]:
        """``{"depth": (H, W) float32 z-depth in metres (0 where nothing is hit), "rgb": (H, W, 3) uint8}``
        seen from ``position`` (the eye, metres) facing ``yaw`` degrees (0 faces -z, +90 faces -x)."""
        ...

# Hidden benchmark/test hooks of the render binding (not in __all__).
def _cast_rays(
    scene: Scene,
    origins: np.ndarray,
    dirs: np.ndarray,
    num_threads: int = 1,
    max_distance: float = ...,
) -> np.ndarray:
    """Hit distances (N,) float32 in metres, inf for a miss, of rays (N, 3) float32 origins / unit dirs."""
    ...

def _scene_from_arrays(vertices: np.ndarray, triangles: np.ndarray) -> Scene:
    """A scene from (N, 3) float32 vertices in metres and (M, 3) uint32 triangles."""
    ...

def _box_apartment_arrays(seed: int = 0, furniture_per_room: int = 7) -> tuple[np.ndarray, np.ndarray]:
    """The 12 m x 12 m box apartment fixture as (vertices (N, 3) float32, triangles (M, 3) uint32)."""
    ...
