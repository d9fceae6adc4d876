"""Topology spec → OMPL state space, and numpy ↔ OMPL state conversion.

OMPL's Python bindings cannot override ``StateSpace.distance`` (there is no
trampoline: a Python override is never called by the C++ planners), so every
metric is built by composing OMPL's *native* spaces. The exact metric of each:

============ ============================================ ==================================
component    wrapped (true) OMPL space                    naive twin OMPL space
============ ============================================ ==================================
Circle       ``SO2StateSpace``: ``min(|Δ|, 2π−|Δ|)``     ``RealVectorStateSpace(1)`` on
                                                          ``[0, 2π]``: ``|Δ|``
Interval     ``RealVectorStateSpace(1)``: ``|Δ|``         the same
Box          ``RealVectorStateSpace(n)``: ``||Δ||₂``      the same
SE2          ``SE2StateSpace``, weights ``[1, w]``        compound ``R²`` (1) + ``R`` on
                                                          ``[0, 2π]`` (weight ``w``)
SE3          ``SE3StateSpace``, weights ``[1, 2w]``       compound ``R³`` (1) + ``R³`` of
             (OMPL's SO(3) distance is the half angle)    roll-pitch-yaw (weight ``w``)
============ ============================================ ==================================

The components sit in one ``CompoundStateSpace`` with the spec's component
weights, so the OMPL distance is ``Σ w_c d_c``, exactly
:meth:`Spec.distance <cspace_ompl.spaces.Spec.distance>`. Interpolation is
OMPL's: shorter arc on SO2, component-wise on SE2, linear + SLERP on SE3.

A state's reals (``copyFromReals`` order) are the configuration columns for the
wrapped space, and the naive coordinates for the twin.

``OmplSpace(spec, metric, uniform_only=True)`` builds each Interval as a bounded
``TimeStateSpace`` instead: the same metric ``|Δ|`` (``fabs`` where RealVector(1)
loops and takes a square root), the same linear interpolation, extent, bounds,
serialisation and ``sampleUniform`` draw (``uniformReal(low, high)``), so a seeded
planner that only samples uniformly grows the *same tree* -- with a third less of
OMPL's own time on a 7-DoF arm, which is nearly all nearest-neighbour distance calls
(``benchmarks/bench_space_layout.py``). Its ``sampleUniformNear`` differs (it clamps
onto a bound where RealVector clips the interval), so only planners registered as
``uniform_only`` (RRT, RRTConnect) get it.
"""

from __future__ import annotations

import threading
from itertools import repeat

import numpy as np

from .._checks import check_array, check_instance
from .._ompl import ob, og
from ..topology._common import TWO_PI
from ._spec import Spec, check_metric

__all__ = ["OmplSpace"]


class OmplSpace:
    """An OMPL ``CompoundStateSpace`` built from a :class:`Spec`, for one metric.

    Parameters
    ----------
    spec : Spec
    metric : {"wrapped", "naive"}
        ``"wrapped"`` builds the true topology, ``"naive"`` its twin with angles
        as reals in ``[0, 2π)``.

    Notes
    -----
    The OMPL objects live as long as this Python object. Do not keep instances
    in module globals: nanobind reports still-alive objects as leaks at exit.
    Conversions are not thread-safe per state object, but distinct states may
    be converted concurrently.
    """

    def __init__(self, spec: Spec, metric: str = "wrapped", *, uniform_only: bool = False) -> None:
        check_instance(spec, Spec, "spec")
        check_metric(metric)
        self.spec = spec
        self.metric = metric
        self.space = ob.CompoundStateSpace()
        self.space.setName(f"{spec.ascii_notation} ({metric})")
        layout = []
        for comp, w in zip(spec.components, spec.weights):
            # each component builds its own OMPL space (Component.ompl_space); the
            # uniform-only layout swaps intervals for the cheaper TimeStateSpace
            sub = _time_interval(comp) if uniform_only else None
            layout.append(type(comp).__name__ if sub is None else "TimeInterval")
            if sub is None:
                sub = comp.ompl_space(metric)
            self.space.addSubspace(sub, w * comp.ompl_weight(metric))
        self.space.setup()
        self.n_reals = spec.n_coords if metric == "wrapped" else spec.n_naive
        self._get = self.space.getValueAddressAtIndex
        # One C++ call reads all reals (serialize into a buffer), where reading them
        # one by one costs a binding call each; only where the layouts provably agree
        # (checked once per layout: the check costs more than the rest of a plan's setup).
        key = (metric, tuple(layout))
        ok = _SERIALIZES.get(key)
        if ok is None:
            ok = _SERIALIZES[key] = self.space.getSerializationLength() == 8 * self.n_reals and (
                _check_serialize(self)
            )
        self._serializes = ok
        self._tls = threading.local()
        # Hot-path conversion for the naive twin without SE(3): the reals are
        # the configuration except that angles live in [0, 2π).
        self._naive_angles = None
        if metric == "naive" and spec.n_naive == spec.n_coords:  # no rotation twin
            self._naive_angles = np.nonzero(spec.wrapped_mask)[0]

    # -- conversions -------------------------------------------------------------
    def reals_from_config(self, q) -> np.ndarray:
        """The reals of configuration(s) ``q``: (d,) → (n_reals,), (N, d) → (N, n_reals)."""
        if self.metric == "wrapped":
            return self.spec.wrap(q)
        return self.spec.naive_from_config(q)

    def config_from_reals(self, reals) -> np.ndarray:
        """Inverse of :meth:`reals_from_config`."""
        if self.metric == "wrapped":
            return self.spec.wrap(reals)
        return self.spec.config_from_naive(reals)

    def state_from_config(self, q, state: ob.State | None = None) -> ob.State:
        """Write configuration ``q`` (shape (d,)) into ``state`` (allocated if None)."""
        if state is None:
            state = self.space.allocState()
        self.space.copyFromReals(state, self.reals_from_config(q).tolist())
        return state

    def reals_from_state(self, state: ob.State) -> np.ndarray:
        """The raw reals of an OMPL state, shape (n_reals,) (a new array)."""
        if self._serializes:
            read = getattr(self._tls, "read", None)
            if read is None:  # one buffer per thread: PRM converts from two
                read = self._tls.read = self.state_reader()
            return read(state).copy()
        n = self.n_reals
        return np.fromiter(map(self._get, repeat(state, n), range(n)), float, n)

    def state_reader(self):
        """A function ``read(state) -> ndarray (n_reals,)`` that writes the state's
        reals into **one buffer of its own** and returns it (the same array at every
        call: copy it to keep it; one reader per thread). For the checker callbacks,
        which hand the values straight to a compiled check: 0.15 µs per state, against
        about 2 µs for :meth:`reals_from_state`'s index reads.

        Returns None when the space's serialisation is not its reals in order.
        """
        if not self._serializes:
            return None
        buf = np.zeros(self.n_reals)
        cap = _capsule(buf)
        serialize = self.space.serialize

        def read(state):
            serialize(cap, state)
            return buf

        read.buffer = buf  # keeps the memory alive as long as the reader
        return read

    def config_from_state(self, state: ob.State) -> np.ndarray:
        """Configuration of an OMPL state, shape (d,). This is the hot path of
        every validity callback, so it does the least work that is correct:

        * wrapped space: the reals as OMPL holds them (SO2 values in ``[-π, π]``,
          unit quaternions of either sign: the same points of the manifold);
        * naive twin: angles mapped from ``[0, 2π)`` back to ``[-π, π)``.

        :meth:`configs_from_path` returns fully normalised configurations.
        """
        r = self.reals_from_state(state)
        if self.metric == "wrapped":
            return r
        idx = self._naive_angles
        if idx is not None:
            v = r[idx]
            r[idx] = v - TWO_PI * (v >= np.pi)
            return r
        return self.config_from_reals(r)

    def configs_from_path(self, path: og.PathGeometric) -> np.ndarray:
        """All states of an OMPL geometric path, shape (N, d)."""
        check_instance(path, og.PathGeometric, "path")
        states = path.getStates()
        if not states:
            return np.empty((0, self.spec.n_coords))
        raw = np.array([self.reals_from_state(s) for s in states])
        return self.config_from_reals(raw)

    def path_from_configs(self, si: ob.SpaceInformation, configs) -> og.PathGeometric:
        """An OMPL ``PathGeometric`` through the configurations ``configs`` (N, d)."""
        check_instance(si, ob.SpaceInformation, "si")
        configs = check_array(configs, "configs", ndim=(1, 2))
        path = og.PathGeometric(si)
        state = self.space.allocState()
        for q in np.atleast_2d(configs):
            self.state_from_config(q, state)
            path.append(state)  # PathGeometric copies the state
        return path

    # -- checks ------------------------------------------------------------------------
    def sanity_checks(self) -> None:
        """Run OMPL's ``StateSpace::sanityChecks`` (raises RuntimeError on failure).

        The no-argument form is not bound; OMPL's own tolerance of
        ``eps = DBL_EPSILON`` fails on T², SE(2) and SE(3) through rounding, so
        this uses ``zero = DBL_EPSILON``, ``eps = FLT_EPSILON`` and all flags.
        """
        import sys

        self.space.sanityChecks(sys.float_info.epsilon, float(np.finfo(np.float32).eps), 0xFFFFFFFF)


#: (metric, component type names) -> does ``serialize`` write the reals in order?
_SERIALIZES: dict[tuple, bool] = {}

#: The capsule name nanobind accepts for a ``void *`` argument (kept alive here:
#: a capsule stores the pointer to its name, not a copy).
_NB_HANDLE = b"nb_handle"
_capsule_new = None


def _capsule(buf: np.ndarray):
    """A ``void *`` capsule on ``buf``'s memory, for ``StateSpace.serialize``."""
    global _capsule_new
    if _capsule_new is None:
        import ctypes  # lazily: only planning needs it

        fn = ctypes.pythonapi.PyCapsule_New
        fn.restype = ctypes.py_object
        fn.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_void_p]
        _capsule_new = fn
    return _capsule_new(buf.ctypes.data, _NB_HANDLE, None)


def _time_interval(comp):
    """A bounded ``TimeStateSpace`` for an Interval component (the metric ``|Δ|``
    of ``RealVectorStateSpace(1)``, computed with ``fabs``), else None."""
    from ._components import IntervalComponent

    if type(comp) is not IntervalComponent:
        return None
    space = ob.TimeStateSpace()
    space.setBounds(float(comp.lower), float(comp.upper))
    return space


def _check_serialize(ospace: OmplSpace) -> bool:
    """Does ``serialize`` write the reals in ``getValueAddressAtIndex`` order? Checked
    on one state with distinct values (a layout this code does not know fails it)."""
    n = ospace.n_reals
    state = ospace.space.allocState()  # owned by Python (freeState would free it twice)
    probe = np.arange(1.0, n + 1) / (n + 2)  # distinct values
    ospace.space.copyFromReals(state, probe.tolist())
    values = np.array([ospace.space.getValueAddressAtIndex(state, i) for i in range(n)])
    buf = np.full(n + 1, np.nan)  # one spare: nothing may be written past the reals
    try:
        ospace.space.serialize(_capsule(buf), state)
    except (TypeError, ValueError, AttributeError, OSError):
        return False
    return bool(np.array_equal(buf[:n], values) and np.isnan(buf[n]))
