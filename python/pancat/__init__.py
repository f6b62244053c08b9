"""pancat from Python: pantograph–catenary dynamics with NumPy arrays.

The functions mirror the ``pancat`` command line and return what it prints
with ``--json`` as dicts, with NumPy arrays for histories, matrices and
responses. Everything is computed by the pancat Rust crates (the extension
module ``pancat._native``); this module only turns paths, JSON strings and
dicts into the libraries' JSON text and arrays into NumPy arrays.

* ``simulate(system, speed_kmh=None, history=True)`` — time simulation
  (``pancat simulate``); ``sweep(system, variants)`` — one run per dict of
  overrides, the runs four at a time where they can be.
* ``modes(catenary_or_system)`` — natural modes (``pancat modes``).
* ``freq(system, frequencies_hz, catenary_spring=None)`` — frequency
  response (``pancat freq``); ``linear(system)`` — A, B, C, D.
* ``care(a, b, q, r, n=None)``, ``lqr(a, b, q, r, n=None)`` — Riccati and
  LQR with SciPy's and python-control's conventions; ``lqr_design(design)``
  (``pancat lqr DESIGN.json``).
* ``optimize(spec)`` (``pancat optimize``), ``run_study(path)``
  (``pancat run``); ``check(system, limits)`` (``pancat check``).

``simulate``, ``modes``, ``linear``, ``freq`` and ``check`` take
``overrides={"catenary.sine_terms": 40, "pantographs[0].head_mass": 9.5}``:
fields changed before the description is read, checked exactly as the
CLI's ``--set PATH=VALUE`` checks them.

A ``system`` (or catenary, design, optimisation) is a path to a JSON file,
a JSON string or a dict in the file format. SI units throughout; speeds in
km/h as the names say. Bad input raises ``ValueError`` with pancat's
message naming the field and the rule; the GIL is released while pancat
computes, and ``optimize`` and ``run_study`` stop on ``KeyboardInterrupt``.
"""

from __future__ import annotations

import json
import os
from typing import Any, Dict, List, NamedTuple, Optional, Sequence, Union

import numpy as np

from . import _native
from ._native import Modes

__all__ = [
    "CareSolution",
    "FrequencyResponse",
    "LinearSystem",
    "Modes",
    "Simulation",
    "care",
    "check",
    "freq",
    "history_columns",
    "linear",
    "lqr",
    "lqr_design",
    "modes",
    "optimize",
    "run_study",
    "simulate",
    "sweep",
]

__version__ = _native.__version__

Description = Union[str, "os.PathLike[str]", Dict[str, Any]]


class _Source(NamedTuple):
    text: str
    path: Optional[str]


def _source(
    obj: Description, what: str = "system", overrides: Optional[Dict[str, Any]] = None
) -> _Source:
    """JSON text from a dict, a JSON string or a path to a JSON file, with
    ``overrides`` (path -> value) applied as the CLI's ``--set`` applies them."""
    if isinstance(obj, dict):
        src = _Source(json.dumps(obj), None)
    elif isinstance(obj, str) and obj.lstrip().startswith("{"):
        src = _Source(obj, None)
    elif isinstance(obj, (str, os.PathLike)):
        path = os.fspath(obj)
        with open(path, encoding="utf-8") as f:
            src = _Source(f.read(), path)
    else:
        raise TypeError(
            f"{what}: expected a path, a JSON string or a dict, got {type(obj).__name__}"
        )
    if overrides:
        if not isinstance(overrides, dict):
            raise TypeError(
                f"overrides: expected a dict of path -> value, got {type(overrides).__name__}"
            )
        pairs = [f"{path}={json.dumps(value)}" for path, value in overrides.items()]
        with _Where(src.path):
            src = _Source(_native.with_overrides(src.text, pairs), src.path)
    return src


class _Where:
    """Prefixes pancat's ValueError messages with the file they came from, as the CLI does."""

    def __init__(self, path: Optional[str]):
        self.path = path

    def __enter__(self) -> None:
        return None

    def __exit__(self, kind, err, tb) -> bool:
        if kind is ValueError and self.path is not None:
            raise ValueError(f"{self.path}: {err}") from None
        return False


def _spring(catenary_spring: Union[None, float, str]):
    """(auto, value) for the native functions."""
    if catenary_spring is None:
        return False, None
    if isinstance(catenary_spring, str):
        if catenary_spring.strip() == "auto":
            return True, None
        raise ValueError(
            f"catenary_spring: expected N/m or 'auto', got {catenary_spring!r}"
        )
    return False, float(catenary_spring)


# --------------------------------------------------------------- simulation


class Simulation:
    """The result of :func:`simulate`.

    ``summary``: the report as a dict, the same content as ``pancat simulate
    --json`` (status, steps, per-pantograph metrics such as ``delta_f``,
    warnings). ``history``: with ``history=True``, one dict per pantograph
    (in the system's order) of 1-D float64 arrays named as the columns of
    the CSV that ``pancat simulate --history`` writes (:func:`history_columns`),
    SI units; else ``None``.
    """

    __slots__ = ("summary", "history")

    def __init__(self, summary: Dict[str, Any], history: Optional[List[Dict[str, np.ndarray]]]):
        self.summary = summary
        self.history = history

    def __repr__(self) -> str:
        dfs = ", ".join(f"{p['delta_f']:.2f}" for p in self.summary["pantographs"])
        return (
            f"<pancat.Simulation {self.summary['system']!r} at {self.summary['speed_kmh']} km/h: "
            f"{self.summary['status']}, ΔF = [{dfs}] N>"
        )


def simulate(
    system: Description,
    speed_kmh: Optional[float] = None,
    history: bool = True,
    history_every: int = 1,
    overrides: Optional[Dict[str, Any]] = None,
) -> Simulation:
    """Runs a time simulation (``pancat simulate``).

    ``speed_kmh`` overrides the system's ``speed_kmh``; ``history`` records
    the time histories at the contact points, every ``history_every``-th step;
    ``overrides`` changes fields first (as ``--set``).
    """
    src = _source(system, "system", overrides)
    if history and (not isinstance(history_every, int) or history_every < 1):
        raise ValueError(f"history_every: must be an integer >= 1, got {history_every!r}")
    with _Where(src.path):
        summary, hist = _native.simulate(
            src.text,
            None if speed_kmh is None else float(speed_kmh),
            history_every if history else None,
        )
    return Simulation(json.loads(summary), hist)


def sweep(
    system: Description,
    variants: List[Dict[str, Any]],
    speed_kmh: Optional[float] = None,
    statistics: bool = False,
) -> List[Dict[str, Any]]:
    """Runs ``system`` once per entry of ``variants``, each a dict of
    overrides (path -> value, as ``simulate``'s ``overrides``), with the
    metrics only (and the filtered statistics if ``statistics``).

    Returns one report dict per variant, in order, as
    ``simulate(...).summary`` gives it; a variant the model rejects gives
    ``{"error": message}`` and the others go on. The runs share each
    catenary's modes and go in parallel, four at a time on one core where
    they can (one plain passive two-mass pantograph each, one catenary and
    one speed, no statistics, at most 128 modes): the same numbers as one
    by one, to the bit, in about 0.6 of the time at M = 20.
    """
    src = _source(system, "system")
    texts = []
    for i, v in enumerate(variants):
        if not isinstance(v, dict):
            raise TypeError(f"variants[{i}]: expected a dict of path -> value, got {type(v).__name__}")
        pairs = [f"{path}={json.dumps(value)}" for path, value in v.items()]
        if speed_kmh is not None:
            pairs.append(f"speed_kmh={json.dumps(float(speed_kmh))}")
        with _Where(src.path):
            texts.append(_native.with_overrides(src.text, pairs) if pairs else src.text)
    results = _native.simulate_many(texts, bool(statistics))
    return [json.loads(s) if s is not None else {"error": e} for s, e in results]


def history_columns() -> List[str]:
    """The names of a history's columns, in order (pancat's CSV header)."""
    return list(_native.history_columns())


# ------------------------------------------------------------------ modes


def modes(catenary_or_system: Description, overrides: Optional[Dict[str, Any]] = None) -> Modes:
    """The kept natural modes of a catenary, or of a system's catenary (``pancat modes``).

    The result has ``frequencies_hz``, ``modal_masses`` (arrays), ``n_modes``,
    ``length``, ``sine_terms``, ``wave_speed``, ``report()`` (the dict that
    ``pancat modes --json`` prints), ``shapes(x)`` (contact-wire and messenger
    shapes, arrays of shape (n_modes, len(x))) and ``static_stiffness(x)``.
    """
    src = _source(catenary_or_system, "catenary_or_system", overrides)
    with _Where(src.path):
        return _native.modes(src.text)


# ------------------------------------------------------ frequency response


class LinearSystem:
    """The pantograph as a linear system, ẋ = A x + B u, y = C x + D u.

    ``a``, ``b``, ``c``, ``d``: float64 arrays; ``states``, ``inputs``,
    ``outputs``: their names (from pancat); ``catenary_spring``: the spring
    used (N/m) or ``None``. Unpacks as ``A, B, C, D = pancat.linear(...)``,
    so ``control.ss(*pancat.linear(system))`` works.
    """

    __slots__ = ("a", "b", "c", "d", "states", "inputs", "outputs", "catenary_spring")

    def __init__(self, a, b, c, d, states, inputs, outputs, catenary_spring):
        self.a, self.b, self.c, self.d = a, b, c, d
        self.states, self.inputs, self.outputs = list(states), list(inputs), list(outputs)
        self.catenary_spring = catenary_spring

    def __iter__(self):
        return iter((self.a, self.b, self.c, self.d))

    def __repr__(self) -> str:
        return (
            f"<pancat.LinearSystem states={self.states} inputs={self.inputs} "
            f"outputs={self.outputs}>"
        )


def linear(
    system: Description,
    catenary_spring: Union[None, float, str] = None,
    open_loop: bool = False,
    overrides: Optional[Dict[str, Any]] = None,
) -> LinearSystem:
    """The linear model of a pantograph, or of a system's first pantograph (``pancat freq``'s model).

    ``catenary_spring``: N/m, ``"auto"`` (the system's catenary's average
    stiffness) or ``None``; ``open_loop`` leaves feedback gains out.
    """
    src = _source(system, "system", overrides)
    auto, value = _spring(catenary_spring)
    with _Where(src.path):
        (a, b, c, d), states, inputs, outputs, k = _native.linear(
            src.text, auto, value, bool(open_loop)
        )
    return LinearSystem(a, b, c, d, states, inputs, outputs, k)


class FrequencyResponse:
    """The result of :func:`freq`.

    ``frequency_hz``: the frequencies (Hz); ``transfer``: complex array of
    shape (len(frequency_hz), len(outputs), len(inputs)), the transfer
    matrix C(jωI − A)⁻¹B + D at each frequency; ``poles``: complex poles of
    A (1/s); ``states``, ``inputs``, ``outputs``: names; ``report``: the dict
    that ``pancat freq --json`` prints (magnitudes and phases).
    """

    __slots__ = ("frequency_hz", "transfer", "poles", "states", "inputs", "outputs", "report")

    def __init__(self, frequency_hz, transfer, poles, linear_system, report):
        self.frequency_hz = frequency_hz
        self.transfer = transfer
        self.poles = poles
        self.states = linear_system.states
        self.inputs = linear_system.inputs
        self.outputs = linear_system.outputs
        self.report = report

    def response(self, output: str, input: Optional[str] = None) -> np.ndarray:
        """The complex response of one output to one input (default: the first, the catenary height)."""
        j = 0 if input is None else self.inputs.index(input)
        return self.transfer[:, self.outputs.index(output), j]

    def __repr__(self) -> str:
        return f"<pancat.FrequencyResponse {len(self.frequency_hz)} frequencies, outputs={self.outputs}>"


def freq(
    system: Description,
    frequencies_hz: Union[float, Sequence[float], np.ndarray],
    catenary_spring: Union[None, float, str] = None,
    open_loop: bool = False,
    overrides: Optional[Dict[str, Any]] = None,
) -> FrequencyResponse:
    """Frequency response of a pantograph, or of a system's first pantograph (``pancat freq``)."""
    f = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
    if f.ndim != 1:
        raise ValueError(f"frequencies_hz: must be one-dimensional, got shape {f.shape}")
    src = _source(system, "system", overrides)
    auto, value = _spring(catenary_spring)
    with _Where(src.path):
        report, transfer, poles = _native.freq(src.text, f.tolist(), auto, value, bool(open_loop))
        lin = linear(src.text, catenary_spring, open_loop)
    return FrequencyResponse(f.copy(), transfer, poles, lin, json.loads(report))


def check(
    system: Description,
    limits: Description,
    overrides: Optional[Dict[str, Any]] = None,
) -> Dict[str, Any]:
    """A system's filtered contact-force statistics against a limits file
    (``pancat check --json``): a dict with ``rows`` (speed, pantograph,
    metric, range, value, pass) and the overall ``pass``. A failed limit is a
    verdict in the result, not an exception."""
    src = _source(system, "system", overrides)
    lim = _source(limits, "limits")
    return json.loads(_native.check(src.text, lim.text))


# ------------------------------------------------------------ control design


class CareSolution(NamedTuple):
    """The stabilising solution of a continuous-time algebraic Riccati equation."""

    x: np.ndarray
    """X, n×n."""
    k: np.ndarray
    """K = R⁻¹(BᵀX + Nᵀ), m×n (u = −K x)."""
    poles: np.ndarray
    """Eigenvalues of A − BK (complex), sorted by real part, 1/s."""
    relative_residual: float
    stability_margin: float
    """−max Re λ(A − BK), 1/s."""


def _matrix(name: str, m) -> np.ndarray:
    a = np.asarray(m)
    if np.iscomplexobj(a):
        raise ValueError(f"{name}: must be real, got a complex array")
    a = np.asarray(a, dtype=np.float64)
    if a.ndim == 0:
        a = a.reshape(1, 1)
    if a.ndim != 2:
        raise ValueError(f"{name}: must be a 2-D array, got shape {a.shape}")
    return a


def care(a, b, q, r, n=None) -> CareSolution:
    """Solves AᵀX + XA − (XB + N)R⁻¹(BᵀX + Nᵀ) + Q = 0 for the stabilising X.

    The convention of ``scipy.linalg.solve_continuous_are(a, b, q, r, s=n)``.
    Returns X, K = R⁻¹(BᵀX + Nᵀ), the closed-loop poles, the relative
    residual and the stability margin. Bad shapes or a problem with no
    stabilising solution raise ``ValueError`` with pancat's message.
    """
    args = [_matrix(k, v) for k, v in (("a", a), ("b", b), ("q", q), ("r", r))]
    nn = None if n is None else _matrix("n", n)
    x, k, poles, res, margin = _native.care(*args, nn)
    return CareSolution(x, k, poles, res, margin)


def lqr(a, b, q, r, n=None):
    """LQR gain with python-control's convention: ``K, X, E = lqr(A, B, Q, R[, N])``.

    K = R⁻¹(BᵀX + Nᵀ) minimises ∫ xᵀQx + uᵀRu + 2xᵀNu for u = −Kx; X is the
    Riccati solution, E the closed-loop poles.
    """
    s = care(a, b, q, r, n)
    return s.k, s.x, s.poles


def lqr_design(design: Description) -> Dict[str, Any]:
    """Runs an LQR design file (``pancat lqr DESIGN.json --json``) and returns its report."""
    src = _source(design, "design")
    base = os.path.dirname(os.path.abspath(src.path)) if src.path else None
    with _Where(src.path):
        return json.loads(_native.lqr_design(src.text, base))


# ------------------------------------------------------- optimisation, studies


def optimize(
    spec: Description,
    threads: Optional[int] = None,
    base_dir: Union[None, str, "os.PathLike[str]"] = None,
) -> Dict[str, Any]:
    """Runs an optimisation (``pancat optimize``).

    Returns ``{"report": ..., "best_system": ...}``: the report that ``pancat
    optimize --json`` prints and the base system with the best parameters.
    System paths in a dict or JSON string are relative to ``base_dir``
    (default: the working folder). ``KeyboardInterrupt`` stops the search.
    """
    if threads is not None and (not isinstance(threads, int) or threads < 1):
        raise ValueError(f"threads: must be an integer >= 1, got {threads!r}")
    if isinstance(spec, dict) or (isinstance(spec, str) and spec.lstrip().startswith("{")):
        src = _source(spec, "spec")
        report, best = _native.optimize(
            None, src.text, os.fspath(base_dir or "."), None, threads
        )
    else:
        path = os.fspath(spec)
        with _Where(path):
            report, best = _native.optimize(path, None, ".", None, threads)
    return {"report": json.loads(report), "best_system": json.loads(best)}


def run_study(
    path: Union[str, "os.PathLike[str]"],
    results: Union[str, "os.PathLike[str]"] = "results",
    fresh: bool = False,
    figures: bool = True,
    threads: Optional[int] = None,
) -> Dict[str, Any]:
    """Runs one study file and writes ``results/<study>/`` (``pancat run STUDY.json``).

    Returns what the run did: ``name``, ``dir``, ``points``, ``computed``,
    ``reused``, ``failed``, ``complete``, ``figures``, ``warnings`` and
    ``table`` (the content of ``table.json``). ``KeyboardInterrupt`` stops
    it; the points finished are cached for the next run.
    """
    if threads is not None and (not isinstance(threads, int) or threads < 1):
        raise ValueError(f"threads: must be an integer >= 1, got {threads!r}")
    return json.loads(
        _native.run_study(os.fspath(path), os.fspath(results), bool(fresh), bool(figures), threads)
    )
