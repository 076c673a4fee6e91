"""Type stubs of the native module ``nasch._nasch`` (the Rust half; use ``nasch`` itself)."""

from typing import Any, Dict, List, Optional, Tuple

import numpy as np
import numpy.typing as npt

EMPTY: int
#: The words each enumerated parameter accepts, from the Rust registries.
WORDS: Dict[str, List[str]]

def simulate(
    model: str,
    vmax: Optional[int],
    p: Optional[float],
    p0: Optional[float],
    road: Tuple[Optional[str], Optional[float], Tuple[Optional[float], Optional[float]],
                Optional[Tuple[int, int]]],
    length: Optional[int],
    warmup: Optional[int],
    steps: Optional[int],
    sample_every: Optional[int],
    replicas: Optional[int],
    seed: Optional[int],
    initial: Optional[str],
    observables: List[str],
    detectors: Optional[int],
    x_max: Optional[int],
    threads: Optional[int],
    progress: bool,
    zones: List[Tuple[int, int, Optional[float], Optional[int]]],
    windows: List[Tuple[str, int, int, Optional[int]]],
    profile: bool,
    lanes: Optional[int],
    lane_change: Tuple[Optional[float], Optional[str], Optional[str], Optional[int], Optional[bool]],
    slow: Tuple[Optional[float], Optional[int], Optional[float]],
) -> Dict[str, Any]: ...
def theory(
    source: str,
    observable: str,
    vmax: Optional[int],
    p: Optional[float],
    density: Optional[float],
    x_max: Optional[int],
    n: Optional[int],
    length: Optional[int],
    alpha: Optional[float],
    beta: Optional[float],
) -> Dict[str, Any]: ...
def space_time(
    model: str,
    vmax: Optional[int],
    p: Optional[float],
    p0: Optional[float],
    density: float,
    length: Optional[int],
    warmup: Optional[int],
    seed: Optional[int],
    initial: Optional[str],
    sites: int,
    steps: int,
    first_site: Optional[int],
) -> npt.NDArray[np.uint8]: ...
def sweep(
    model: str,
    vmax: Optional[List[int]],
    p: Optional[List[float]],
    p0: Optional[float],
    road: Tuple[Optional[str], Optional[List[float]], Tuple[Optional[List[float]], Optional[List[float]]]],
    length: Optional[int],
    warmup: Optional[int],
    steps: Optional[int],
    sample_every: Optional[int],
    replicas: Optional[int],
    seed: Optional[int],
    initial: Optional[str],
    x_max: int,
    threads: Optional[int],
    progress: bool,
    zones: List[Tuple[int, int, Optional[float], Optional[int]]],
    zone_axes: Tuple[Optional[List[float]], Optional[List[int]], Optional[List[int]]],
) -> Tuple[Dict[str, Any], str]: ...
def load_panel(path: str) -> str: ...
def run_config(
    path: str,
    quick: bool,
    seed: Optional[int],
    threads: Optional[int],
    progress: bool,
) -> Dict[str, Any]: ...
