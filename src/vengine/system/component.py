"""The one interface every component of the virtual engine implements.

A component owns a block of the global state vector ``y`` (its ``state_names``; may be
empty for pure connectors) and adds its contribution to the global residual
``F(t, y, ẏ) = 0`` and to the Jacobians ``∂F/∂y`` and ``∂F/∂ẏ`` — on its own rows and on
the rows of the components it is connected to (a bearing adds its force to the rows of
the crankshaft and the block). The solver only ever sees ``F`` and its Jacobians; it does
not know which component it steps.

Mechanical bodies follow the first-order form ``q̇ − v = 0`` and
``M(q) v̇ − Q(t, q, v) = 0``: generalised forces of connectors enter the second group of
rows with a minus sign (``F_rows −= Q``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np


@dataclass(frozen=True)
class Layout:
    """Where every component's states live in the global vector."""

    slices: Mapping[str, slice]  # component name -> its own block
    names: tuple[str, ...]  # global state names "component.state"

    @property
    def size(self) -> int:
        return len(self.names)

    def index(self, component: str, state: str | None = None) -> np.ndarray:
        """Global indices of a component's states (all, or the one named ``state``)."""
        sl = self.slices[component]
        idx = np.arange(sl.start, sl.stop)
        if state is None:
            return idx
        names = [n.split(".", 1)[1] for n in self.names[sl]]
        try:
            return idx[[names.index(state)]]
        except ValueError:
            raise KeyError(f"component {component!r} has no state {state!r}") from None

    def owner(self, row: int) -> tuple[str, str]:
        """(component, state) of global row ``row``."""
        comp, state = self.names[row].split(".", 1)
        return comp, state


@runtime_checkable
class Component(Protocol):
    """States, residual and Jacobian of one part of the engine (module docstring)."""

    name: str

    @property
    def state_names(self) -> tuple[str, ...]:
        """Names of the states this component owns (in order)."""
        ...

    def bind(self, layout: Layout) -> None:
        """Receive the global layout; look up the indices of connected components here."""
        ...

    def initial_state(self) -> np.ndarray:
        """Initial values of the own states (same order as ``state_names``)."""
        ...

    def residual(
        self, t: float, y: np.ndarray, ydot: np.ndarray, F: np.ndarray, Jy: np.ndarray,
        Jyd: np.ndarray,
    ) -> None:
        """Add this component's terms to ``F`` and the Jacobians ``Jy = ∂F/∂y``,
        ``Jyd = ∂F/∂ẏ`` (all global, modified in place)."""
        ...

    def outputs(self, t: float, y: np.ndarray, ydot: np.ndarray) -> dict[str, float]:
        """Named result channels at this state (SI); may be empty."""
        ...


# Optional: a component whose Jacobian has state-independent terms may also define
# ``constant_jacobian(Jy, Jyd)``, called once after ``bind``; those terms are then not
# added by ``residual`` (the assembly starts every evaluation from them).
#
# Optional batching: a component may define ``batch_key`` (hashable; None: on its own)
# and a class method ``batch(members)``. The System collects the components of one class
# with equal ``batch_key`` (in their order) and, once after ``bind`` and
# ``constant_jacobian``, asks ``batch`` for a group evaluator: an object whose
# ``residual(t, y, ydot, F, Jy, Jyd)`` adds the terms of all members in one call (e.g. one
# compiled kernel with precomputed index arrays), or None (then each member's
# ``residual`` is called). The members' own ``residual`` stays the reference: the group
# must give the same F and Jacobians to rounding (``System(..., batch=False)``).
