"""hps: hydro-pneumatic truck suspensions from Python.

The same computations as the ``hps`` command line (the same Rust library
functions), returning data: numpy arrays for matrices, responses and time
histories, and the ``--json`` documents as Python objects. Units are SI
throughout except where a name says otherwise (``_hz``, ``_kmh``, ``_mm``,
``_kn``, ``_percent``), exactly as in the CLI's JSON and CSV columns.

>>> import hps
>>> v = hps.Vehicle.from_file("fixtures/saglam2016.json")
>>> ss = v.linearise(conductor_diameter_mm=20)
>>> G = v.frf([1.0, 2.0, 5.0], conductor_diameter_mm=20)   # [output, input, frequency]

Errors raise :class:`HpsError` (a ``ValueError``) with the CLI's message,
naming the field or option, the value and the unit.
"""

from __future__ import annotations

import json
import os
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import _hps
from ._hps import HpsError

__all__ = [
    "HpsError",
    "Vehicle",
    "StateSpace",
    "ModalTable",
    "state_space_frf",
    "report",
    "__version__",
]
__version__ = _hps.__version__

_Design = Union[str, float, int]


def _design(
    conductor_diameter_mm: Optional[float] = None,
    unconnected: bool = False,
    conductor_friction: Optional[str] = None,
    conductor_dynamics: Optional[str] = None,
) -> Tuple[Optional[float], bool, Optional[str], Optional[str]]:
    """The CLI's design flags as the native module takes them."""
    d = None if conductor_diameter_mm is None else float(conductor_diameter_mm)
    return (d, bool(unconnected), conductor_friction, conductor_dynamics)


def _join(values: Iterable[Any]) -> str:
    """A list as the CLI's comma-separated flag value."""
    if isinstance(values, str):
        return values
    return ",".join(str(v) for v in values)


class ModalTable:
    """The modal table of ``hps linearise`` (its ``modes`` in the JSON): one
    row per mode (a complex pair counted once), in the CLI's order.

    Columns (numpy arrays): ``frequency_hz`` (undamped natural frequency,
    Hz), ``damping_ratio`` (dimensionless), ``eigenvalue`` (complex, 1/s:
    real part 1/s, imaginary part rad/s), and ``labels`` (the mode's name:
    bounce, pitch, hop, group in/anti-phase hop, conductor). ``len()`` is
    the number of modes; ``rows()`` gives the JSON's dicts back.
    """

    def __init__(self, modes: List[Dict[str, Any]]):
        self._rows = [dict(m) for m in modes]
        self.labels: List[str] = [m["label"] for m in modes]
        self.frequency_hz = np.array([m["natural_frequency_hz"] for m in modes], dtype=float)
        self.damping_ratio = np.array([m["damping_ratio"] for m in modes], dtype=float)
        self.eigenvalue = np.array(
            [complex(m["eigenvalue_re_per_s"], m["eigenvalue_im_rad_per_s"]) for m in modes],
            dtype=complex,
        )

    def __len__(self) -> int:
        return len(self.labels)

    def rows(self) -> List[Dict[str, Any]]:
        """The modes as the JSON's dicts (label, eigenvalue_re_per_s,
        eigenvalue_im_rad_per_s, natural_frequency_hz, damping_ratio)."""
        return [dict(r) for r in self._rows]

    def __repr__(self) -> str:
        w = max([len("mode")] + [len(l) for l in self.labels])
        lines = [f"{'mode':<{w}}  {'frequency_hz':>12}  {'damping_ratio':>13}"]
        for l, f, z in zip(self.labels, self.frequency_hz, self.damping_ratio):
            lines.append(f"{l:<{w}}  {f:>12.4f}  {z:>13.4f}")
        return "\n".join(lines)


class StateSpace:
    """The linear model of ``hps linearise --json``.

    ``x' = A x + B u``, ``y = C x + D u + E du/dt``, SI units; ``u`` is the
    road displacement under each axle (m), measured from the static
    equilibrium. ``E`` is the tyre-damping feedthrough of the road velocity
    (all zero when the tyres are undamped).

    Attributes: ``A, B, C, D, E`` (numpy float64 arrays); ``state_names``,
    ``input_names``, ``output_names`` and the matching ``*_units``;
    ``operating_point`` (as in the JSON); ``modes`` (a :class:`ModalTable`);
    ``valve_linearisation``
    (the line the CLI prints); ``json`` (the whole document as a dict).
    """

    def __init__(self, doc: Dict[str, Any]):
        self.json = doc
        ss = doc["state_space"]

        def mat(key: str, rows: int, cols: int) -> np.ndarray:
            return np.array(ss[key], dtype=float).reshape(rows, cols)

        n, m, p = len(ss["states"]), len(ss["inputs"]), len(ss["outputs"])
        self.A = mat("A", n, n)
        self.B = mat("B", n, m)
        self.C = mat("C", p, n)
        self.D = mat("D", p, m)
        self.E = mat("E", p, m)
        self.state_names = [s["name"] for s in ss["states"]]
        self.input_names = [s["name"] for s in ss["inputs"]]
        self.output_names = [s["name"] for s in ss["outputs"]]
        self.state_units = [s["unit"] for s in ss["states"]]
        self.input_units = [s["unit"] for s in ss["inputs"]]
        self.output_units = [s["unit"] for s in ss["outputs"]]
        self.operating_point = doc["operating_point"]
        self.modes = ModalTable(doc["modes"])
        self.valve_linearisation = doc["valve_linearisation"]

    def frf(self, freqs_hz: Sequence[float]) -> "Frf":
        """This model's response at ``freqs_hz`` (Hz) by
        :func:`state_space_frf`, named with its signals. For a vehicle's
        design it equals :meth:`Vehicle.frf` where the model has no unsteady
        conductor (those are closed with their exact impedance there)."""
        g = state_space_frf(self.A, self.B, self.C, self.D, freqs_hz, E=self.E)
        g.output_names, g.input_names = list(self.output_names), list(self.input_names)
        g.valve_linearisation = self.valve_linearisation
        return g

    def to_control(self):
        """The python-control ``StateSpace`` ``(A, B, C, D)`` with hps's signal names.

        python-control has no derivative feedthrough: a non-zero ``E`` is
        refused (an :class:`HpsError`), since dropping it would change the
        response. Needs ``pip install control``.
        """
        try:
            import control
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("to_control() needs python-control: pip install control") from e
        if np.any(self.E != 0.0):
            raise HpsError(
                "E (derivative feedthrough of the road velocity, N s/m) is non-zero: "
                "python-control's StateSpace has no E term"
            )
        return control.ss(
            self.A,
            self.B,
            self.C,
            self.D,
            states=self.state_names,
            inputs=self.input_names,
            outputs=self.output_names,
        )

    def __repr__(self) -> str:
        return (
            f"<hps.StateSpace {len(self.state_names)} states, {len(self.input_names)} inputs, "
            f"{len(self.output_names)} outputs; valve: {self.valve_linearisation}>"
        )


class Frf(np.ndarray):
    """A complex frequency response ``[output, input, frequency]`` (numpy
    array) carrying ``freqs_hz``, ``output_names``, ``input_names``,
    ``method`` (the FRF method hps used) and ``valve_linearisation``."""

    freqs_hz: np.ndarray
    output_names: List[str]
    input_names: List[str]
    method: str
    valve_linearisation: str


class Vehicle:
    """A validated vehicle description (the JSON vehicle file).

    Build it with :meth:`from_file` or :meth:`from_json`; an invalid file
    raises :class:`HpsError` naming the field, the value, the range and the
    unit. Analyses take the CLI's design flags as keyword arguments:
    ``conductor_diameter_mm`` (every conductor), ``unconnected`` (remove the
    conductors), ``conductor_friction`` (``"laminar"`` | ``"all-regime"``)
    and ``conductor_dynamics`` (``"quasi-steady"`` | ``"inertance"`` |
    ``"unsteady"``); ``None`` keeps what the file says.
    """

    def __init__(self, json_text: str, source: Optional[str] = None):
        # Canonical, validated JSON; every call hands it to the native module.
        self._json = _hps.vehicle_from_json(json_text)
        self.source = source

    @classmethod
    def from_file(cls, path: Union[str, os.PathLike]) -> "Vehicle":
        """Reads and validates a vehicle file (JSON)."""
        path = os.fspath(path)
        return cls(_hps.vehicle_from_file(path), source=path)

    @classmethod
    def from_json(cls, text: str) -> "Vehicle":
        """Parses and validates vehicle JSON text."""
        return cls(text)

    def to_json(self) -> str:
        """The vehicle as JSON text (hps's canonical form; reads back equal)."""
        return self._json

    @property
    def name(self) -> str:
        return json.loads(self._json)["name"]

    def __repr__(self) -> str:
        return f"<hps.Vehicle {self.name!r}>"

    def linearise(
        self,
        conductor_diameter_mm: Optional[float] = None,
        unconnected: bool = False,
        valve: str = "stochastic",
        all_outputs: bool = False,
        conductor_friction: Optional[str] = None,
        conductor_dynamics: Optional[str] = None,
    ) -> StateSpace:
        """``hps linearise --json``: the linear model about the static equilibrium.

        ``valve``: ``"stochastic"`` (at the vehicle's reference road),
        ``"tangent"``, ``"harmonic:<m/s>"`` or ``"harmonic-flow:<m^3/s>"``.
        ``all_outputs`` adds strut forces, strokes, body acceleration, flows
        and pressures to the tyre forces.
        """
        design = _design(conductor_diameter_mm, unconnected, conductor_friction, conductor_dynamics)
        text = _hps.linearise(self._json, design, valve, bool(all_outputs))
        return StateSpace(json.loads(text))

    def frf(
        self,
        freqs_hz: Sequence[float],
        conductor_diameter_mm: Optional[float] = None,
        unconnected: bool = False,
        valve: str = "stochastic",
        conductor_friction: Optional[str] = None,
        conductor_dynamics: Optional[str] = None,
    ) -> Frf:
        """Tyre force per road displacement (N/m) at ``freqs_hz`` (Hz, positive,
        increasing), as ``hps frf`` computes it: complex, ``[output, input,
        frequency]``. Unsteady conductors use their exact impedance."""
        f = np.asarray(freqs_hz, dtype=float).ravel()
        design = _design(conductor_diameter_mm, unconnected, conductor_friction, conductor_dynamics)
        raw, p, m, outs, ins, method, valve_text = _hps.frf(
            self._json, [float(x) for x in f], design, valve
        )
        return _frf(raw, p, m, f, outs, ins, method, valve_text)

    def simulate_bump(
        self,
        speed_kmh: float = 5.0,
        height_m: float = 0.10,
        length_m: float = 1.0,
        conductor_diameter_mm: Optional[float] = None,
        unconnected: bool = False,
        conductor_friction: Optional[str] = None,
        conductor_dynamics: Optional[str] = None,
        rtol: float = 1e-7,
        sample_rate_hz: float = 200.0,
        side: str = "both",
    ) -> Dict[str, np.ndarray]:
        """``hps simulate bump``: the nonlinear run over the 1 - cos bump
        (``side``: ``"both"``, or ``"left"``/``"right"`` for a full-layout
        vehicle's one-sided bump).

        Returns the histories as ``{column: numpy array}``, named as the CSV's
        columns (``time_s``, ``z_r_F_m``, ``F_t_F_n``, ...). A run that stops
        early raises :class:`HpsError`.
        """
        design = _design(conductor_diameter_mm, unconnected, conductor_friction, conductor_dynamics)
        names, raw = _hps.simulate_bump(
            self._json, design, float(rtol), float(sample_rate_hz),
            float(speed_kmh), float(height_m), float(length_m), str(side),
        )
        return _columns(names, raw)

    def simulate_road(
        self,
        speed_kmh: float,
        road_class: str = "A",
        band_cycles_per_m: Tuple[float, float] = (0.01, 0.5),
        seed: int = 1,
        distance_m: float = 1000.0,
        conductor_diameter_mm: Optional[float] = None,
        unconnected: bool = False,
        conductor_friction: Optional[str] = None,
        conductor_dynamics: Optional[str] = None,
        rtol: float = 1e-7,
        sample_rate_hz: float = 200.0,
        coherence: Optional[str] = None,
    ) -> Dict[str, np.ndarray]:
        """``hps simulate road``: the nonlinear run on a seeded ISO 8608 road
        (class A-E, band in cycles/m, analysed length in m), columns as in
        the CSV. ``coherence`` (a full-layout vehicle): ``"isotropic"`` (the
        default), ``"one"`` or the path of a coherence CSV, as ``--coherence``."""
        design = _design(conductor_diameter_mm, unconnected, conductor_friction, conductor_dynamics)
        names, raw = _hps.simulate_road(
            self._json, design, float(rtol), float(sample_rate_hz), float(speed_kmh),
            road_class, _join(band_cycles_per_m), int(seed), float(distance_m),
            coherence,
        )
        return _columns(names, raw)

    def table2(
        self,
        designs: Union[str, Sequence[_Design]] = ("10", "20", "30", "unconnected"),
        conductor_friction: Optional[str] = None,
        conductor_dynamics: Optional[str] = None,
    ) -> Dict[str, Any]:
        """``hps table2 --json`` as a Python object: peak tyre forces over the
        5 km/h bump beside the paper's. ``designs``: ``"unconnected"`` and/or
        conductor diameters in mm."""
        return json.loads(
            _hps.table2(
                self._json, _join(designs), _design(None, False, conductor_friction, conductor_dynamics)
            )
        )

    def table3(
        self,
        designs: Union[str, Sequence[_Design]] = ("10", "20", "30", "unconnected"),
        road_class: str = "A",
        band_cycles_per_m: Tuple[float, float] = (0.01, 0.5),
        speeds_kmh: Union[str, Sequence[float]] = (60, 70, 80, 90),
        seed: int = 2016,
        distance_m: float = 1000.0,
        spectral_only: bool = False,
        conductor_friction: Optional[str] = None,
        conductor_dynamics: Optional[str] = None,
        coherence: Optional[str] = None,
    ) -> Dict[str, Any]:
        """``hps table3 --json`` as a Python object: tandem DLSC (percent),
        spectral and (unless ``spectral_only``) time domain."""
        return json.loads(
            _hps.table3(
                self._json,
                _join(designs),
                _design(None, False, conductor_friction, conductor_dynamics),
                road_class,
                _join(band_cycles_per_m),
                _join(speeds_kmh),
                int(seed),
                float(distance_m),
                bool(spectral_only),
                coherence,
            )
        )


    def optimise(
        self,
        weight: Optional[float] = None,
        pareto: Optional[int] = None,
        schedule: bool = False,
        speeds_kmh: Union[str, Sequence[float]] = (60, 70, 80, 90),
        road_class: str = "A",
        band_cycles_per_m: Tuple[float, float] = (0.01, 0.5),
        bounds_mm: Tuple[float, float] = (5, 40),
        worst: bool = False,
        no_reynolds_limit: bool = False,
        conductor_friction: Optional[str] = None,
        conductor_dynamics: Optional[str] = None,
        coherence: Optional[str] = None,
    ) -> Dict[str, Any]:
        """``hps optimise --json`` as a Python object: conductor sizing on
        clarabel. ``weight`` (0-1) gives the weighted optimum, ``pareto``
        (2-201 points) the Pareto front of static against dynamic load
        sharing, ``schedule`` the semi-active schedule; with neither
        ``weight`` nor ``pareto`` the weighted optimum at 0.5 (as the CLI).
        ``speeds_kmh`` (km/h), ``road_class`` (A-E), ``band_cycles_per_m``
        and ``bounds_mm`` (the diameter's search interval, mm) are the CLI's
        flags; ``worst`` minimises the worst DLSC over the speeds instead of
        the mean; ``no_reynolds_limit`` drops the bump's Re <= 2300
        constraint; ``coherence`` (a full-layout vehicle) is ``--coherence``:
        ``"isotropic"`` (the default), ``"one"`` or a coherence CSV's path.
        Keys: ``tool``, ``weighted``, ``front``, ``schedule`` (``None`` when
        not asked for)."""
        return json.loads(
            _hps.optimise(
                self._json,
                conductor_friction,
                conductor_dynamics,
                None if weight is None else float(weight),
                None if pareto is None else int(pareto),
                bool(schedule),
                road_class,
                _join(band_cycles_per_m),
                _join(speeds_kmh),
                _join(bounds_mm),
                bool(worst),
                bool(no_reynolds_limit),
                coherence,
            )
        )


def _frf(raw, p, m, f, outs, ins, method, valve_text) -> Frf:
    g = np.frombuffer(raw, dtype=np.complex128).reshape(p, m, len(f)).copy().view(Frf)
    g.freqs_hz = f
    g.output_names = outs
    g.input_names = ins
    g.method = method
    g.valve_linearisation = valve_text
    return g


def state_space_frf(
    A: npt.ArrayLike,
    B: npt.ArrayLike,
    C: npt.ArrayLike,
    D: npt.ArrayLike,
    freqs_hz: Sequence[float],
    E: Optional[npt.ArrayLike] = None,
) -> Frf:
    """The frequency response ``C (jwI - A)^-1 B + D + jw E`` of any state
    space at ``freqs_hz`` (Hz, positive, increasing), complex ``[output,
    input, frequency]``: the evaluator of ``hps frf --state-space`` (modal
    fast path when the eigenvectors are well conditioned, Hessenberg, dense
    LU; the chosen one checked by iterative refinement in ``A`` and ``B``). ``A`` is n x n, ``B``
    n x m, ``C`` p x n, ``D`` and ``E`` p x m; an :class:`HpsError` names a
    matrix of the wrong shape or with a non-finite entry."""
    mats = {}
    for name, x in (("A", A), ("B", B), ("C", C), ("D", D), ("E", E)):
        if x is None:
            continue
        a = np.ascontiguousarray(np.asarray(x, dtype=float))
        if a.ndim != 2:
            raise HpsError(f"{name}: expected a 2-D matrix, got {a.ndim} dimension(s) of shape {a.shape}")
        mats[name] = a
    n = mats["A"].shape[0]
    m = mats["B"].shape[1]
    p = mats["C"].shape[0]
    f = np.asarray(freqs_hz, dtype=float).ravel()
    raw, p, m, outs, ins, method, _ = _hps.state_space_frf(
        n, m, p,
        *(mats[k].tobytes() for k in "ABCD"),
        mats["E"].tobytes() if "E" in mats else None,
        [float(x) for x in f],
    )
    return _frf(raw, p, m, f, outs, ins, method, "")


def _columns(names: List[str], raw: bytes) -> Dict[str, np.ndarray]:
    rows = np.frombuffer(raw, dtype=np.float64).reshape(-1, len(names))
    return {name: rows[:, k].copy() for k, name in enumerate(names)}


def report(
    vehicle: Union[str, os.PathLike, Vehicle],
    out: Union[str, os.PathLike],
    spectral_only: bool = False,
    conductor_friction: Optional[str] = None,
    conductor_dynamics: Optional[str] = None,
    designs: Optional[Union[str, Sequence[_Design]]] = None,
    compare: Optional[Union[str, os.PathLike]] = None,
) -> int:
    """``hps report``: writes the whole study to the folder ``out`` (replaced
    as a whole; an existing folder must be empty or an hps report) and
    returns the number of files. ``vehicle`` is a file path or a
    :class:`Vehicle`; ``designs`` (``"unconnected"`` and/or diameters in
    mm) is ``--designs`` (default: the paper's); ``compare`` (a full-layout
    vehicle only) is ``--compare``, the vehicle file of another
    interconnection of the same truck."""
    if not isinstance(vehicle, Vehicle):
        vehicle = Vehicle.from_file(vehicle)
    source = vehicle.source if vehicle.source is not None else f"<Python Vehicle {vehicle.name!r}>"
    return _hps.report(
        vehicle._json,
        source,
        os.fspath(out),
        bool(spectral_only),
        conductor_friction,
        conductor_dynamics,
        None if designs is None else _join(designs),
        None if compare is None else os.fspath(compare),
    )
