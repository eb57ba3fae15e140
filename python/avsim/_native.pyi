"""Type stubs of the native module ``avsim._native`` (written by hand, checked by tests)."""

import os

__version__: str

class Scene:
    """A 3D indoor scene (metres, y up)."""

    @staticmethod
    def shoebox(size: tuple[float, float, float], absorption: list[float]) -> Scene: ...
    @staticmethod
    def from_file(path: str | os.PathLike[str], up_axis: str = "y") -> Scene: ...
    def export(self, path: str | os.PathLike[str]) -> None: ...
    @property
    def num_triangles(self) -> int: ...
    @property
    def name(self) -> str: ...
    @property
    def bounds(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]: ...
