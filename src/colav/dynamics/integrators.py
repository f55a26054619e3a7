"""Pure fixed-step integrators.

``f(y) -> dy/dt`` is autonomous within one step (inputs are held constant over the step, a
zero-order hold). States are tuples of floats: for a 6-state vessel this is several times faster
in CPython than small numpy arrays, and the functions stay pure (no mutation).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

State = tuple[float, ...]


def euler_step(f: Callable[[State], Sequence[float]], y: State, h: float) -> State:
    """Explicit Euler, order 1. For tests and comparison only."""
    k = f(y)
    return tuple(yi + h * ki for yi, ki in zip(y, k))


def rk4_step(f: Callable[[State], Sequence[float]], y: State, h: float) -> State:
    """Classical 4th-order Runge-Kutta step of size ``h`` (global error O(h^4))."""
    k1 = f(y)
    y2 = tuple(yi + 0.5 * h * ki for yi, ki in zip(y, k1))
    k2 = f(y2)
    y3 = tuple(yi + 0.5 * h * ki for yi, ki in zip(y, k2))
    k3 = f(y3)
    y4 = tuple(yi + h * ki for yi, ki in zip(y, k3))
    k4 = f(y4)
    h6 = h / 6.0
    return tuple(
        yi + h6 * (a + 2.0 * b + 2.0 * c + d) for yi, a, b, c, d in zip(y, k1, k2, k3, k4)
    )


INTEGRATORS: dict[str, Callable] = {"rk4": rk4_step, "euler": euler_step}
