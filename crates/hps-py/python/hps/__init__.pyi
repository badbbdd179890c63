# Type stubs of the `hps` Python package (see __init__.py for the docs).
import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

class HpsError(ValueError):
    """Bad input or a failed computation; the message names the field or
    option, the value and the unit, as the command line does."""

_Design = Union[str, float, int]

class ModalTable:
    labels: List[str]
    frequency_hz: npt.NDArray[np.float64]
    damping_ratio: npt.NDArray[np.float64]
    eigenvalue: npt.NDArray[np.complex128]
    def __init__(self, modes: List[Dict[str, Any]]) -> None: ...
    def __len__(self) -> int: ...
    def rows(self) -> List[Dict[str, Any]]: ...

class StateSpace:
    json: Dict[str, Any]
    A: npt.NDArray[np.float64]
    B: npt.NDArray[np.float64]
    C: npt.NDArray[np.float64]
    D: npt.NDArray[np.float64]
    E: npt.NDArray[np.float64]
    state_names: List[str]
    input_names: List[str]
    output_names: List[str]
    state_units: List[str]
    input_units: List[str]
    output_units: List[str]
    operating_point: Dict[str, Any]
    modes: ModalTable
    valve_linearisation: str
    def __init__(self, doc: Dict[str, Any]) -> None: ...
    def frf(self, freqs_hz: Sequence[float] | npt.ArrayLike) -> Frf: ...
    def to_control(self) -> Any: ...

class Frf(npt.NDArray[np.complex128]):
    freqs_hz: npt.NDArray[np.float64]
    output_names: List[str]
    input_names: List[str]
    method: str
    valve_linearisation: str

class Vehicle:
    source: Optional[str]
    def __init__(self, json_text: str, source: Optional[str] = ...) -> None: ...
    @classmethod
    def from_file(cls, path: Union[str, os.PathLike[str]]) -> Vehicle: ...
    @classmethod
    def from_json(cls, text: str) -> Vehicle: ...
    def to_json(self) -> str: ...
    @property
    def name(self) -> str: ...
    def linearise(
        self,
        conductor_diameter_mm: Optional[float] = ...,
        unconnected: bool = ...,
        valve: str = ...,
        all_outputs: bool = ...,
        conductor_friction: Optional[str] = ...,
        conductor_dynamics: Optional[str] = ...,
    ) -> StateSpace: ...
    def frf(
        self,
        freqs_hz: Sequence[float] | npt.ArrayLike,
        conductor_diameter_mm: Optional[float] = ...,
        unconnected: bool = ...,
        valve: str = ...,
        conductor_friction: Optional[str] = ...,
        conductor_dynamics: Optional[str] = ...,
    ) -> Frf: ...
    def simulate_bump(
        self,
        speed_kmh: float = ...,
        height_m: float = ...,
        length_m: float = ...,
        conductor_diameter_mm: Optional[float] = ...,
        unconnected: bool = ...,
        conductor_friction: Optional[str] = ...,
        conductor_dynamics: Optional[str] = ...,
        rtol: float = ...,
        sample_rate_hz: float = ...,
        side: str = ...,
    ) -> Dict[str, npt.NDArray[np.float64]]: ...
    def simulate_road(
        self,
        speed_kmh: float,
        road_class: str = ...,
        band_cycles_per_m: Tuple[float, float] = ...,
        seed: int = ...,
        distance_m: float = ...,
        conductor_diameter_mm: Optional[float] = ...,
        unconnected: bool = ...,
        conductor_friction: Optional[str] = ...,
        conductor_dynamics: Optional[str] = ...,
        rtol: float = ...,
        sample_rate_hz: float = ...,
        coherence: Optional[str] = ...,
    ) -> Dict[str, npt.NDArray[np.float64]]: ...
    def table2(
        self,
        designs: Union[str, Sequence[_Design]] = ...,
        conductor_friction: Optional[str] = ...,
        conductor_dynamics: Optional[str] = ...,
    ) -> Dict[str, Any]: ...
    def table3(
        self,
        designs: Union[str, Sequence[_Design]] = ...,
        road_class: str = ...,
        band_cycles_per_m: Tuple[float, float] = ...,
        speeds_kmh: Union[str, Sequence[float]] = ...,
        seed: int = ...,
        distance_m: float = ...,
        spectral_only: bool = ...,
        conductor_friction: Optional[str] = ...,
        conductor_dynamics: Optional[str] = ...,
        coherence: Optional[str] = ...,
    ) -> Dict[str, Any]: ...
    def optimise(
        self,
        weight: Optional[float] = ...,
        pareto: Optional[int] = ...,
        schedule: bool = ...,
        speeds_kmh: Union[str, Sequence[float]] = ...,
        road_class: str = ...,
        band_cycles_per_m: Tuple[float, float] = ...,
        bounds_mm: Tuple[float, float] = ...,
        worst: bool = ...,
        no_reynolds_limit: bool = ...,
        conductor_friction: Optional[str] = ...,
        conductor_dynamics: Optional[str] = ...,
        coherence: Optional[str] = ...,
    ) -> Dict[str, Any]: ...

def state_space_frf(
    A: npt.ArrayLike,
    B: npt.ArrayLike,
    C: npt.ArrayLike,
    D: npt.ArrayLike,
    freqs_hz: Sequence[float] | npt.ArrayLike,
    E: Optional[npt.ArrayLike] = ...,
) -> Frf: ...

def report(
    vehicle: Union[str, os.PathLike[str], Vehicle],
    out: Union[str, os.PathLike[str]],
    spectral_only: bool = ...,
    conductor_friction: Optional[str] = ...,
    conductor_dynamics: Optional[str] = ...,
    designs: Optional[Union[str, Sequence[_Design]]] = ...,
    compare: Optional[Union[str, os.PathLike[str]]] = ...,
) -> int: ...
