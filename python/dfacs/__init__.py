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
from typing import Any, Dict, List, Mapping, NamedTuple, Optional, Tuple, TypedDict, Union

import numpy as np
import numpy.typing as npt

from . import _dfacs

NX, NU, NW, NP = _dfacs.sizes()
"""The sizes of x, u, w and p in this build's layout."""

X_NAMES = _dfacs.element_names("x")
U_NAMES = _dfacs.element_names("u")
W_NAMES = _dfacs.element_names("w")
P_NAMES = _dfacs.element_names("p")

Array = npt.NDArray[np.float64]

QuaternionWarning = _dfacs.QuaternionWarning
QuaternionWarning.__module__ = __name__


def signal_name(name: str) -> str:
    """The one mapping from element names to signal names: every character
    other than a letter, digit or _ becomes _ (F_T.1 -> F_T_1)."""
    return _dfacs.signal_name(name)


class Params:
    """A full parameter set: the Taiji default with overrides by name (the
    names of `dfacs rhs`'s "params": m_S, J_S as three rows, assemblies as a
    list of two objects with k_p, S_TT, ...)."""

    __slots__ = ("flat",)

    def __init__(self, flat: npt.ArrayLike) -> None:
        values = np.asarray(flat, dtype=np.float64)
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


def _batch(x: npt.ArrayLike, u: Optional[npt.ArrayLike], w: Optional[npt.ArrayLike]):
    """x as (N, NX) rows, u and w as one row for all states or one each:
    contiguous float64, copied only where the caller's arrays are not."""
    xs = np.asarray(x, dtype=np.float64)
    single = xs.ndim == 1

    def rows(v: Optional[npt.ArrayLike], zero: Array) -> Array:
        a = zero if v is None else np.asarray(v, dtype=np.float64)
        return np.ascontiguousarray(np.atleast_2d(a))

    return single, np.ascontiguousarray(np.atleast_2d(xs)), rows(u, _ZERO_U), rows(w, _ZERO_W)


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
            x,
            _ZERO_U if u is None else np.asarray(u, dtype=np.float64),
            _ZERO_W if w is None else np.asarray(w, dtype=np.float64),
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


class _Run(TypedDict):
    """The keys of every `Run`."""

    t: Array
    """(N,) [s], the output times."""
    x: Array
    """(N, NX), the state at each row (columns X_NAMES)."""
    u: Array
    """(N, NU), u as the plant saw it from each row on: the held command
    and its noise (a row at a control sample has that sample's)."""
    w: Array
    """(N, NW), w at each row: the disturbance models and their noise."""
    status: str
    """"complete", or "failed: why" (the rows end at the failure)."""
    warnings: List[str]
    metadata: Dict[str, Any]
    """run.json's record: program, version, model hashes, origin, status,
    the resolved scenario (every parameter, x0, tolerances), work, warnings,
    columns."""


class Run(_Run, total=False):
    """What `simulate` returns: the output rows and the run's record; where
    the scenario flies a `[controller]`, its signals at each row too (as
    `history.npz` holds them), each with its `*_names`."""

    y: Array
    """(N, m), the measurements as the controller took them."""
    y_names: List[str]
    u_command: Array
    """(N, p), its commands before saturation."""
    u_command_names: List[str]
    xc: Array
    """(N, n), its state."""
    xc_names: List[str]
    saturated: Array
    """(N, p), the samples each command was saturated in the interval
    ending at the row."""
    saturated_names: List[str]


def simulate(scenario: Union[str, os.PathLike, Mapping[str, Any]]) -> Run:
    """Runs a scenario in memory: TOML text, the path of a TOML file, or a
    dict with the TOML file's tables and keys (numpy arrays allowed). No
    run folder is written. Bad input raises ValueError with the message of
    `dfacs simulate`; Ctrl-C stops the run after its step and raises
    KeyboardInterrupt."""
    if isinstance(scenario, Mapping):
        _refuse_non_finite(scenario, "")
        text = json.dumps(scenario, default=_plain)
        run = _dfacs.simulate(text, "scenario dict", "json")
    elif isinstance(scenario, os.PathLike) or ("\n" not in scenario and os.path.isfile(scenario)):
        path = os.fspath(scenario)
        run = _dfacs.simulate(path, path, "path")
    else:
        run = _dfacs.simulate(scenario, "scenario", "toml")
    run["metadata"] = json.loads(run["metadata"])
    return run  # type: ignore[return-value]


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
    memory: the reduced continuous form A, B, E, c, C, D, the zero-order-hold
    form Ad, Bd, Ed, cd at Ts, the full Jacobians, signal names and units
    (state_names, input_names, disturbance_names, ...), the eigenvalues and
    the model's provenance, as attributes."""

    def __init__(self, fields: dict) -> None:
        self.__dict__.update(fields)

    def to_control(self, discrete: bool = False, disturbances: bool = False):
        """A python-control StateSpace with signal names (python-control is
        an optional dependency: pip install control). Inputs are u, or
        [u; w] with `disturbances`; outputs are the states (C = I)."""
        import control

        inputs = list(self.input_names)
        b, d = (self.Bd if discrete else self.B), self.D
        if disturbances:
            b = np.hstack([b, self.Ed if discrete else self.E])
            d = np.hstack([d, np.zeros((d.shape[0], len(self.disturbance_names)))])
            inputs += list(self.disturbance_names)
        a = self.Ad if discrete else self.A
        args = (a, b, self.C, d) + ((float(self.Ts),) if discrete else ())
        return control.ss(*args, states=list(self.state_names), inputs=inputs,
                          outputs=list(self.state_names))


def linearize(params: ParamsLike = None, t0: float = 0.0, ts: float = 0.1) -> LinearModel:
    """The linear model at the nominal operating point at time t0, with its
    zero-order-hold form at sample time ts."""
    return LinearModel(_dfacs.linearize(_params(params), float(t0), float(ts)))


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
    "Params", "ParamsLike", "QuaternionWarning", "LinearModel", "Run", "Pattern", "JACOBIAN_PATTERNS", "signal_name",
    "nominal_state", "rhs", "jacobians", "jacobian_values",
    "linearize", "simulate", "campaign", "campaign_run",
]
