"""Type stubs of the native module; see each function's docstring.

An option given as None takes the library's default, the same as the CLI flag's (declared once,
in Rust: `placekit eval --help` shows it).
"""

from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
_Path = Union[str, PathLike[str]]
Image = npt.NDArray[np.uint8]

class PlacekitError(Exception):
    """An error of the placekit library; its message names the file or parameter."""

class Model:
    """A trained placekit model (the whole pipeline)."""

    @property
    def classes(self) -> List[str]: ...
    @property
    def config(self) -> Optional[str]: ...
    def summary(self) -> str: ...
    def save(self, path: _Path) -> None: ...
    def to_bytes(self) -> bytes: ...
    def classify(self, image: Image) -> Dict[str, Any]: ...
    def stream(self, **settings: Any) -> "Stream": ...
    def evaluate(self, data: _Path, classes: Optional[Sequence[str]] = None) -> Dict[str, Any]: ...
    def evaluate_sequence(self, path: _Path) -> Dict[str, Any]: ...
    def evaluate_scans(
        self,
        laser_log: Union[_Path, Sequence[_Path]],
        labels: Optional[Union[_Path, Sequence[_Path]]] = None,
        split: Optional[str] = None,
        part: Optional[str] = None,
        max_range: Optional[float] = None,
        lenient: bool = False,
    ) -> Dict[str, Any]: ...
    def sweep_window(
        self,
        sequences: Sequence[_Path],
        windows: Sequence[Union[int, str]],
        resets: Optional[Sequence[str]] = None,
        classes: Optional[Sequence[str]] = None,
        cusum_drift: Optional[float] = None,
        cusum_threshold: Optional[float] = None,
    ) -> Dict[str, Any]: ...
    def _time_rust_stream(self, frames: List[Image]) -> Tuple[float, List[str]]: ...

class Stream:
    """A model running over a sequence of frames."""

    def push(self, image: Image) -> Dict[str, Any]: ...
    def push_scan(
        self,
        ranges: npt.NDArray[np.float32],
        start_angle: float,
        angle_step: float,
        max_range: float,
        timestamp: float = 0.0,
    ) -> Dict[str, Any]: ...
    def reset(self) -> None: ...

def describe(image: Image, **settings: Any) -> Any: ...
def train(data: _Path, classes: Optional[Sequence[str]] = None, **settings: Any) -> Model: ...
def train_scans(
    laser_log: Union[_Path, Sequence[_Path]],
    labels: Optional[Union[_Path, Sequence[_Path]]] = None,
    classes: Optional[Sequence[str]] = None,
    split: Optional[str] = None,
    part: Optional[str] = None,
    scan_stride: Optional[int] = None,
    max_range: Optional[float] = None,
    lenient: bool = False,
    **settings: Any,
) -> Model: ...
def exploratory(
    laser_log: Union[_Path, Sequence[_Path]],
    labels: Optional[Union[_Path, Sequence[_Path]]] = None,
    classes: Optional[Sequence[str]] = None,
    trials: Optional[int] = None,
    train_fraction: Optional[float] = None,
    room_decision: Optional[str] = None,
    scan_stride: Optional[int] = None,
    split: Optional[str] = None,
    part: Optional[str] = None,
    max_range: Optional[float] = None,
    lenient: bool = False,
    **settings: Any,
) -> Dict[str, Any]: ...
def random_splits(
    data: _Path,
    splits: Optional[int] = None,
    train_per_class: Optional[int] = None,
    classes: Optional[Sequence[str]] = None,
    **settings: Any,
) -> Dict[str, Any]: ...
def leave_one_group_out(data: _Path, classes: Optional[Sequence[str]] = None, **settings: Any) -> Dict[str, Any]: ...
def sequence_pairs(sequences: Sequence[_Path], **settings: Any) -> Dict[str, Any]: ...
class LabelledMap:
    """A segmented map with a category per room (:func:`label_map`)."""

    def lookup(self, x: float, y: float) -> Optional[Dict[str, Any]]: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def save_geojson(self, path: _Path) -> None: ...
    def save_picture(self, path: _Path) -> None: ...
    def save_room_ids(self, path: _Path) -> None: ...

def label_map(
    model: Model,
    laser_log: Optional[Union[_Path, Sequence[_Path]]] = None,
    labels: Optional[Union[_Path, Sequence[_Path]]] = None,
    split: Optional[str] = None,
    part: Optional[str] = None,
    map: Optional[_Path] = None,
    resolution: Optional[float] = None,
    method: Optional[str] = None,
    room_decision: Optional[str] = None,
    simulate: bool = False,
    seed: int = 0,
) -> LabelledMap: ...
def load(path: _Path) -> Model: ...
def read_image(path: _Path, grey: bool = False) -> Image: ...
