"""The DFACS model of docs/model.md in process: f(t, x, u, w, p), its exact
Jacobians and simulations of scenarios, over numpy arrays.

    import dfacs
    p = dfacs.Params.taiji()
    x = dfacs.nominal_state(p)
    xdot = dfacs.rhs(0.0, x, params=p)             # (43,)
    xdots = dfacs.rhs(0.0, np.tile(x, (1000, 1)))  # (1000, 43): a batch

Errors are ValueError with the messages of the `dfacs` command line, and
its warnings Python warnings (QuaternionWarning). Wherever `params` is
taken, a Params or a dict of overrides by name (the Taiji default's) will do.
"""

from __future__ import annotations

import json
import os
import warnings
from dataclasses import dataclass
from typing import Any, Dict, List, Mapping, NamedTuple, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import _dfacs

NX, NU, NW, NP = _dfacs.sizes()
"""The sizes of x, u, w and p in this build's layout."""

X_NAMES = _dfacs.signal_names("x")
U_NAMES = _dfacs.signal_names("u")
W_NAMES = _dfacs.signal_names("w")
P_NAMES = _dfacs.signal_names("p")

Array = npt.NDArray[np.float64]

QuaternionWarning = _dfacs.QuaternionWarning
QuaternionWarning.__module__ = __name__


def signal_name(name: str) -> str:
    """The one mapping from docs/model.md's element names to signal names:
    every character other than a letter, digit or _ becomes _ (F_T.1 ->
    F_T_1). Every name dfacs gives (X_NAMES, files) is a signal name already."""
    return _dfacs.signal_name(name)


class Params:
    """A full parameter set: the Taiji default with overrides by name (the
    names of `dfacs rhs`'s "params": m_S, J_S as three rows, assemblies as a
    list of two objects with k_p, S_TT, ...)."""

    __slots__ = ("flat",)

    def __init__(self, flat: npt.ArrayLike) -> None:
        values = _floats("params", flat)
        json.loads(_dfacs.params_json(values))  # checks size and rules
        self.flat: Array = values.copy()

    @staticmethod
    def taiji(overrides: Optional[Mapping[str, Any]] = None) -> "Params":
        """The Taiji default (docs/parameters.md), with `overrides` applied."""
        text = None if overrides is None else json.dumps(overrides)
        return Params(_dfacs.params_flat(text))

    def with_overrides(self, overrides: Mapping[str, Any]) -> "Params":
        """These parameters with `overrides` applied."""
        merged = _merge(self.to_dict(), overrides)
        return Params(_dfacs.params_flat(json.dumps(merged)))

    def to_dict(self) -> dict:
        """Every parameter by name, as `dfacs rhs` takes them."""
        return json.loads(_dfacs.params_json(self.flat))

    def __repr__(self) -> str:
        return f"Params({self.to_dict()!r})"


def _merge(base: dict, overrides: Mapping[str, Any]) -> dict:
    out = dict(base)
    for key, value in overrides.items():
        if key == "assemblies" and isinstance(value, list):
            out[key] = [dict(b, **o) for b, o in zip(base[key], value)]
        else:
            out[key] = value
    return out


_TAIJI: Optional[Array] = None
_ZERO_U = np.zeros(NU)
_ZERO_W = np.zeros(NW)


ParamsLike = Union[Params, Mapping[str, Any], None]
"""A Params, a dict of overrides of the Taiji default by name, or None (the
Taiji default)."""


def _params(params: ParamsLike) -> Array:
    global _TAIJI
    if isinstance(params, Mapping):
        return Params.taiji(params).flat
    if params is not None:
        return params.flat
    if _TAIJI is None:
        _TAIJI = Params.taiji().flat
    return _TAIJI


def _floats(field: str, v: npt.ArrayLike) -> Array:
    """`v` as a C-contiguous float64 array, converted as
    `np.asarray(v, dtype=np.float64)` converts it (float32, integers,
    booleans, either byte order, strided views, lists), copied only where it
    is not one already; what is not real numbers (text, complex) is a
    TypeError naming `field`."""
    a = np.asarray(v)
    if a.dtype.kind not in "biuf":
        try:
            if a.dtype.kind == "c":
                raise TypeError
            a = np.asarray(v, dtype=np.float64)
        except (TypeError, ValueError):
            raise TypeError(f"{field}: expected real numbers, got an array of {a.dtype}") from None
    return np.ascontiguousarray(a, dtype=np.float64)


def _batch(x: npt.ArrayLike, u: Optional[npt.ArrayLike], w: Optional[npt.ArrayLike]):
    """x as (N, NX) rows, u and w as one row for all states or one each:
    contiguous float64, copied only where the caller's arrays are not."""
    xs = _floats("x", x)
    single = xs.ndim == 1

    def rows(field: str, v: Optional[npt.ArrayLike], zero: Array) -> Array:
        return np.atleast_2d(zero if v is None else _floats(field, v))

    return single, np.atleast_2d(xs), rows("u", u, _ZERO_U), rows("w", w, _ZERO_W)


def nominal_state(params: ParamsLike = None) -> Array:
    """The nominal operating point (docs/model.md section 8), (NX,)."""
    return _dfacs.nominal_state(_params(params))


def rhs(
    t: float,
    x: npt.ArrayLike,
    u: Optional[npt.ArrayLike] = None,
    w: Optional[npt.ArrayLike] = None,
    params: ParamsLike = None,
) -> Array:
    """f(t, x, u, w, p): (NX,) for one state, (N, NX) for a batch of N rows
    (u and w one row for all, or one per state; zeros by default)."""
    if isinstance(x, np.ndarray) and x.ndim == 1:
        return _dfacs.rhs1(
            float(t),
            _floats("x", x),
            _ZERO_U if u is None else _floats("u", u),
            _ZERO_W if w is None else _floats("w", w),
            _params(params),
        )
    single, xs, us, ws = _batch(x, u, w)
    out = _dfacs.rhs(float(t), xs, us, ws, _params(params))
    return out[0] if single else out


def jacobians(
    t: float,
    x: npt.ArrayLike,
    u: Optional[npt.ArrayLike] = None,
    w: Optional[npt.ArrayLike] = None,
    params: ParamsLike = None,
) -> Tuple[Array, Array, Array]:
    """The exact df/dx, df/du, df/dw, dense: (NX, NX), (NX, NU), (NX, NW),
    or with a leading batch axis for a batch of states."""
    single, xs, us, ws = _batch(x, u, w)
    jx, ju, jw = _dfacs.jacobians(float(t), xs, us, ws, _params(params))
    return (jx[0], ju[0], jw[0]) if single else (jx, ju, jw)


class Pattern(NamedTuple):
    """The compressed-column sparsity of one Jacobian, known at build time:
    column pointers (ncols + 1) and row indices (nnz), sorted."""

    indptr: npt.NDArray[np.int64]
    indices: npt.NDArray[np.int64]
    shape: Tuple[int, int]

    def csc(self, values: npt.ArrayLike):
        """A scipy.sparse.csc_matrix of one state's `values` (nnz,), as
        `jacobian_values` gives them (scipy is needed for this alone)."""
        from scipy.sparse import csc_matrix

        return csc_matrix((np.asarray(values, dtype=np.float64), self.indices, self.indptr),
                          shape=self.shape)


def _patterns() -> Dict[str, Pattern]:
    out = {}
    for key, cols, (indptr, indices) in zip("xuw", (NX, NU, NW), _dfacs.jacobian_patterns()):
        out[key] = Pattern(np.array(indptr, dtype=np.int64), np.array(indices, dtype=np.int64),
                           (NX, cols))
    return out


JACOBIAN_PATTERNS = _patterns()
"""The patterns of df/dx, df/du and df/dw, by "x", "u", "w"."""


def jacobian_values(
    t: float,
    x: npt.ArrayLike,
    u: Optional[npt.ArrayLike] = None,
    w: Optional[npt.ArrayLike] = None,
    params: ParamsLike = None,
) -> Tuple[Array, Array, Array]:
    """The structural nonzeros of df/dx, df/du, df/dw in the order of
    JACOBIAN_PATTERNS (one pass of the fused generated function): (nnz,)
    each, or (N, nnz) for a batch. For solve_ivp's `jac`:
    `lambda t, y: JACOBIAN_PATTERNS["x"].csc(jacobian_values(t, y)[0])`."""
    single, xs, us, ws = _batch(x, u, w)
    vx, vu, vw = _dfacs.jacobian_values(float(t), xs, us, ws, _params(params))
    return (vx[0], vu[0], vw[0]) if single else (vx, vu, vw)


class UnstableLoopWarning(UserWarning):
    """The loop a run flew has a closed-loop pole on or outside the unit
    circle on the truth model (`Simulation.stability`)."""


class RunWarning(UserWarning):
    """A warning of a run, as `dfacs simulate` writes it to stderr and
    run.json (a test mass that left its gap, a setting given but unused)."""


_SIGNALS = ("y", "u_command", "xc", "saturated")


@dataclass
class Simulation:
    """What `simulate` returns: the series at the output rows and the
    run's verdict, the same judging `dfacs simulate` writes into its run
    folder (`run.json`, `controller.json`, `compliance.json`,
    `budget.json`). `run["t"]` reads a series or signal by name, as the
    dict this class replaces did."""

    t: Array
    """(N,) [s], the output times."""
    x: Array
    """(N, NX), the state at each row (columns X_NAMES)."""
    u: Array
    """(N, NU), u as the plant saw it from each row on: the held command
    and its noise (a row at a control sample has that sample's)."""
    w: Array
    """(N, NW), w at each row: the disturbance models and their noise."""
    signals: Dict[str, Array]
    """A flown controller's signals at each row, as `history.npz` holds
    them: `y` (measurements), `u_command` (commands before saturation),
    `xc` (its state), `saturated` (samples saturated in the interval ending
    at the row); empty without a `[controller]`."""
    signal_names: Dict[str, List[str]]
    """The names of each signal's columns."""
    status: str
    """"complete", or "failed: why" (the rows end at the failure)."""
    warnings: List[str]
    stability: Dict[str, Any]
    """The flown loop on the truth model: {"verdict": "stable",
    "largest_modulus": ...}, "unstable" (with "poles_outside"),
    "not-analysed" (with "why": a multi-rate loop) or "no-loop"."""
    loops: Optional[Dict[str, Any]]
    """controller.json: the controller, its measurements, the closed-loop
    poles and margins on the truth model ("flown"), an LQG's design."""
    compliance: Optional[Dict[str, Any]]
    """compliance.json: the residual acceleration against the requirement
    per axis (a complete `[controller]` run's; {"not_judged": why} where
    the run is too short for a spectrum)."""
    requirement_met: Optional[bool]
    excursions: List[Dict[str, Any]]
    """Per test mass: its largest offset per ORF axis [m], its largest
    share of the gap and that axis."""
    budget: Optional[Dict[str, Any]]
    """budget.json: the run against its linear noise budget."""
    saturated: Dict[str, float]
    """Per controller output: the control samples it was saturated in."""
    effort: Dict[str, float]
    """Per block of u: the RMS of its norm as applied over the control
    samples [its unit]."""
    violated: bool
    """The requirement broken or the loop unstable: what
    `dfacs simulate --fail-on-violation` exits 3 for."""
    metadata: Dict[str, Any]
    """run.json's record: program, version, door, model hashes, origin,
    status, loop, the resolved scenario (every parameter, x0, tolerances),
    work, warnings, columns."""
    summary: str
    """What `dfacs simulate` prints."""
    folder: Optional[str] = None
    """The run folder written, where `output` was given."""

    def __getitem__(self, key: str) -> Any:
        if key in _SIGNALS:
            return self.signals[key]
        if key.endswith("_names") and key[: -len("_names")] in _SIGNALS:
            return self.signal_names[key[: -len("_names")]]
        return getattr(self, key)

    def __contains__(self, key: str) -> bool:
        try:
            self[key]
        except (KeyError, AttributeError):
            return False
        return True


def simulate(scenario: Union[str, os.PathLike, Mapping[str, Any]],
             output: Union[str, os.PathLike, None] = None) -> Simulation:
    """Runs a scenario in process: TOML text, the path of a TOML file, or a
    dict with the TOML file's tables and keys (numpy arrays allowed), and
    judges it as `dfacs simulate` does. With `output`, writes the run
    folder `dfacs simulate -o OUTPUT` writes, file for file. Bad input
    raises ValueError with the message of `dfacs simulate`; a failure of
    the design or the files raises RuntimeError; Ctrl-C stops the run after
    its step and raises KeyboardInterrupt. The run's warnings are issued
    as RunWarning, an unstable loop as UnstableLoopWarning."""
    out = None if output is None else os.fspath(output)
    if isinstance(scenario, Mapping):
        _refuse_non_finite(scenario, "")
        text = json.dumps(scenario, default=_plain)
        run = _dfacs.simulate(text, "scenario dict", "json", out)
    elif _names_a_file(scenario):
        path = os.fspath(scenario)
        run = _dfacs.simulate(path, path, "path", out)
    else:
        run = _dfacs.simulate(scenario, "scenario", "toml", out)
    verdict = json.loads(run["verdict"])
    result = Simulation(
        t=run["t"], x=run["x"], u=run["u"], w=run["w"],
        signals={k: run[k] for k in _SIGNALS if k in run},
        signal_names={k: run[f"{k}_names"] for k in _SIGNALS if k in run},
        status=run["status"], warnings=run["warnings"],
        stability=verdict["stability"], loops=verdict["loops"],
        compliance=verdict["compliance"], requirement_met=verdict["requirement_met"],
        excursions=verdict["excursions"], budget=verdict["budget"],
        saturated=verdict["saturated"], effort=verdict["effort"],
        violated=verdict["violated"], metadata=json.loads(run["metadata"]),
        summary=run["summary"], folder=out,
    )
    for w in result.warnings:
        unstable = result.stability.get("verdict") == "unstable" and w.startswith("the flown loop")
        warnings.warn(w, UnstableLoopWarning if unstable else RunWarning, stacklevel=2)
    return result


def _names_a_file(scenario: Union[str, os.PathLike]) -> bool:
    """Whether `scenario` is the path of a scenario file rather than TOML
    text: a PathLike, or one line that names a file or cannot be TOML (no
    `=`, `[` or `#`: `misspelt.toml`), so that a missing file is reported
    as missing, with the message of `dfacs simulate`."""
    if isinstance(scenario, os.PathLike):
        return True
    if "\n" in scenario or not scenario.strip():
        return False
    return os.path.isfile(scenario) or not any(c in scenario for c in "=[#")


def _refuse_non_finite(value: Any, path: str) -> None:
    """A NaN or infinity has no JSON: refused here, naming its field as
    `dfacs simulate` names a TOML one (initial.zeta1, disturbance[0].area)."""
    if isinstance(value, Mapping):
        for key, item in value.items():
            _refuse_non_finite(item, f"{path}.{key}" if path else str(key))
    elif isinstance(value, (list, tuple, np.ndarray)):
        for k, item in enumerate(value):
            _refuse_non_finite(item, f"{path}[{k}]")
    elif isinstance(value, (float, np.floating)) and not np.isfinite(value):
        raise ValueError(f"scenario dict: {path}: must be finite, got {value}")


def _plain(value: Any) -> Any:
    """numpy arrays and scalars as lists and floats, for json.dumps."""
    if isinstance(value, (np.ndarray, np.generic)):
        return value.tolist()
    raise TypeError(f"scenario: {type(value).__name__} is not a TOML value")


class LinearModel:
    """The linear model of `dfacs linearize` (docs/linear-models.md), in
    memory, under the names of linear.npz: the reduced continuous form A,
    B, E, c, C, D (C the scenario's sensors, or every state), the
    zero-order-hold form Ad, Bd, Ed, cd at Ts, the delays (output_delay,
    computation_delay) and the delayed discrete model (Ad_delayed,
    Bd_delayed, cd_delayed, Cd_delayed), the full Jacobians, signal names
    and units (state_names, output_names, input_names, disturbance_names,
    ...), the eigenvalues and the model's provenance, as attributes."""

    def __init__(self, fields: dict) -> None:
        self.__dict__.update(fields)

    def to_control(self, discrete: bool = False, disturbances: bool = False):
        """A python-control StateSpace with the model's signal names
        (python-control is an optional dependency: pip install control).
        Inputs are u, or [u; w] with `disturbances`; outputs are the
        model's outputs (C), named output_names. The discrete form holds
        the delays as states (Ad_delayed ...) where the model has any."""
        import control

        inputs = list(self.input_names)
        delayed = discrete and (int(self.computation_delay) > 0 or np.any(self.output_delay))
        if delayed:
            a, b, c = self.Ad_delayed, self.Bd_delayed, self.Cd_delayed
            extra = a.shape[0] - len(self.state_names)
            states = list(self.state_names) + [f"delay_{k + 1}" for k in range(extra)]
            e = np.vstack([self.Ed, np.zeros((extra, self.Ed.shape[1]))])
        else:
            a = self.Ad if discrete else self.A
            b = self.Bd if discrete else self.B
            c, states = self.C, list(self.state_names)
            e = self.Ed if discrete else self.E
        d = np.zeros((c.shape[0], b.shape[1]))
        if disturbances:
            b = np.hstack([b, e])
            d = np.hstack([d, np.zeros((d.shape[0], e.shape[1]))])
            inputs += list(self.disturbance_names)
        args = (a, b, c, d) + ((float(self.Ts),) if discrete else ())
        return control.ss(*args, states=states, inputs=inputs, outputs=list(self.output_names))


def linearize(params: ParamsLike = None, t0: float = 0.0, ts: float = 0.1,
              scenario: Union[str, os.PathLike, None] = None,
              design: bool = False) -> LinearModel:
    """The linear model at the nominal operating point at time t0, with its
    zero-order-hold form at sample time ts: of `params` (a Params or a dict
    of overrides of the Taiji default), or of `scenario` (TOML text or the
    path of a file: its parameters, its `[design.params]` over them with
    `design`, and its sensors and delays as outputs), as `dfacs linearize
    [SCENARIO] [--design]` writes it."""
    if scenario is not None and params is not None:
        raise ValueError("linearize: give params or a scenario, not both")
    if scenario is None:
        return LinearModel(_dfacs.linearize(_params(params), float(t0), float(ts)))
    if _names_a_file(scenario):
        text, source = os.fspath(scenario), "path"
    else:
        text, source = scenario, "toml"
    return LinearModel(_dfacs.linearize(_params(None), float(t0), float(ts), text, source,
                                        bool(design)))


def campaign_run(campaign_file: Union[str, os.PathLike], index: int) -> Dict[str, Any]:
    """Run `index` of the campaign file, flown in this process: its record
    as `dfacs campaign run` writes it to runs/NNNNNN.json (dispersed
    values, metrics or the error)."""
    return json.loads(_dfacs.campaign_run(os.fspath(campaign_file), int(index)))


def _fly_one(campaign_file: str, index: int) -> str:
    """A Dask task: one run's record as JSON text."""
    return _dfacs.campaign_run(campaign_file, index)


def campaign(
    campaign_file: Union[str, os.PathLike],
    output: Union[str, os.PathLike],
    client: Any = None,
    resume: bool = False,
) -> Dict[str, Any]:
    """Flies a campaign's runs as tasks on a dask.distributed cluster and
    writes the campaign folder `output` as `dfacs campaign run` does
    (runs/NNNNNN.json as each run ends, then summary.csv, campaign.json and
    the figures): the same runs, bit for bit, as the command line's.

    Each task calls this package in its worker (`campaign_run`), so every
    worker needs the package and the campaign's files at the same path.
    `client` is a `distributed.Client`; without one, a LocalCluster of one
    single-threaded worker process per core is started for the call.
    `resume` finishes a folder this campaign started. Returns
    campaign.json, parsed."""
    from distributed import Client, LocalCluster, as_completed

    path = os.path.abspath(os.fspath(campaign_file))
    out = os.path.abspath(os.fspath(output))
    pending = _dfacs.campaign_pending(path, out, bool(resume))
    own = None
    if client is None:
        cluster = LocalCluster(n_workers=os.cpu_count() or 1, threads_per_worker=1,
                               processes=True, dashboard_address=None)
        own = (cluster, Client(cluster))
        client = own[1]
    try:
        futures = client.map(_fly_one, [path] * len(pending), pending, pure=False)
        for future in as_completed(futures):
            _dfacs.campaign_record(out, future.result())
    finally:
        if own is not None:
            own[1].close()
            own[0].close()
    _dfacs.campaign_summarise(out)
    with open(os.path.join(out, "campaign.json"), encoding="utf-8") as f:
        return json.load(f)


__all__ = [
    "NX", "NU", "NW", "NP", "X_NAMES", "U_NAMES", "W_NAMES", "P_NAMES",
    "Params", "ParamsLike", "QuaternionWarning", "LinearModel", "Simulation",
    "UnstableLoopWarning", "RunWarning", "Pattern", "JACOBIAN_PATTERNS", "signal_name",
    "nominal_state", "rhs", "jacobians", "jacobian_values",
    "linearize", "simulate", "campaign", "campaign_run",
]
