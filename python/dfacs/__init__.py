"""The DFACS model of docs/model.md in process: f(t, x, u, w, p), its exact
Jacobians and simulations of scenarios, over numpy arrays.

    import dfacs
    p = dfacs.Params.taiji()
    x = dfacs.nominal_state(p)
    xdot = dfacs.rhs(0.0, x, params=p)             # (43,)
    xdots = dfacs.rhs(0.0, np.tile(x, (1000, 1)))  # (1000, 43): a batch

Errors are ValueError with the messages of the `dfacs` command line.
"""

from __future__ import annotations

import json
import os
from typing import Any, Mapping, Optional, Tuple, Union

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


def _params(params: Optional[Params]) -> Array:
    global _TAIJI
    if params is not None:
        return params.flat
    if _TAIJI is None:
        _TAIJI = Params.taiji().flat
    return _TAIJI


def _batch(x: npt.ArrayLike, u: Optional[npt.ArrayLike], w: Optional[npt.ArrayLike]):
    xs = np.asarray(x, dtype=np.float64)
    single = xs.ndim == 1
    xs = np.atleast_2d(xs)
    n = xs.shape[0]

    def rows(v: Optional[npt.ArrayLike], size: int) -> Array:
        if v is None:
            return np.zeros((n, size))
        a = np.atleast_2d(np.asarray(v, dtype=np.float64))
        return np.broadcast_to(a, (n, a.shape[1])) if a.shape[0] == 1 else a

    return single, np.ascontiguousarray(xs), np.ascontiguousarray(rows(u, NU)), np.ascontiguousarray(rows(w, NW))


def nominal_state(params: Optional[Params] = None) -> Array:
    """The nominal operating point (docs/model.md section 8), (NX,)."""
    return _dfacs.nominal_state(_params(params))


def rhs(
    t: float,
    x: npt.ArrayLike,
    u: Optional[npt.ArrayLike] = None,
    w: Optional[npt.ArrayLike] = None,
    params: Optional[Params] = None,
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
    params: Optional[Params] = None,
) -> Tuple[Array, Array, Array]:
    """The exact df/dx, df/du, df/dw, dense: (NX, NX), (NX, NU), (NX, NW),
    or with a leading batch axis for a batch of states."""
    single, xs, us, ws = _batch(x, u, w)
    jx, ju, jw = _dfacs.jacobians(float(t), xs, us, ws, _params(params))
    return (jx[0], ju[0], jw[0]) if single else (jx, ju, jw)


def simulate(scenario: Union[str, os.PathLike]) -> dict:
    """Runs a scenario (TOML text, or the path of a TOML file) in memory and
    returns `t` (N,), `x` (N, NX), `status` and the work done; no run folder
    is written. Ctrl-C stops it after its step (KeyboardInterrupt)."""
    text, origin = str(scenario), "scenario"
    if isinstance(scenario, os.PathLike) or (not text.lstrip().startswith(("name", "#", "[")) and os.path.exists(text)):
        origin = os.fspath(scenario)
        with open(origin, encoding="utf-8") as f:
            text = f.read()
    return _dfacs.simulate(text, origin)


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


def linearize(params: Optional[Params] = None, t0: float = 0.0, ts: float = 0.1) -> LinearModel:
    """The linear model at the nominal operating point at time t0, with its
    zero-order-hold form at sample time ts."""
    return LinearModel(_dfacs.linearize(_params(params), float(t0), float(ts)))


__all__ = [
    "NX", "NU", "NW", "NP", "X_NAMES", "U_NAMES", "W_NAMES", "P_NAMES",
    "Params", "LinearModel", "signal_name", "nominal_state", "rhs", "jacobians",
    "linearize", "simulate",
]
