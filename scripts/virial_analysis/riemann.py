"""Exact solution of the Riemann problem for the 1-D Euler equations of an ideal gas.

Follows Toro, *Riemann Solvers and Numerical Methods for Fluid Dynamics* (3rd ed., 2009),
chapter 4: the star-region pressure p* is the root of

    f(p) = f_L(p) + f_R(p) + (u_R - u_L) = 0,

found by Newton iteration (sec. 4.3.1), or, when p* lies below both initial pressures,
from the two-rarefaction expression, which is exact then (eq. 4.46).  The solution at
x/t is then sampled for every wave pattern (sec. 4.5): each of the two non-linear waves
is a shock or a rarefaction, and the contact sits between them.  The case in which the
data generate vacuum (sec. 4.6) is sampled as well, and so are initial states that are
themselves vacuum (rho = 0).

Units: any consistent set; the solver is scale free.  States are (rho, u, p) triples:
density, velocity along the tube and pressure.  gamma is the adiabatic index.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["StarState", "star_state", "exact_riemann"]


@dataclass(frozen=True)
class StarState:
    """The star region between the two non-linear waves, plus the wave speeds.

    Speeds are in the units of u.  For a shock on side K only ``shock_K`` is set; for a
    rarefaction only ``head_K`` and ``tail_K`` are set (the unused ones are NaN).
    When the data generate vacuum, ``vacuum`` is True, p = 0, rho_star_* = 0 and u is NaN;
    the vacuum spans [tail_L, tail_R] (Toro's S*_L, S*_R).
    """

    p: float
    u: float
    rho_star_left: float
    rho_star_right: float
    left_is_shock: bool
    right_is_shock: bool
    shock_left: float = math.nan
    shock_right: float = math.nan
    head_left: float = math.nan
    tail_left: float = math.nan
    head_right: float = math.nan
    tail_right: float = math.nan
    vacuum: bool = False
    iterations: int = 0


def _sound_speed(rho: float, p: float, gamma: float) -> float:
    return math.sqrt(gamma * p / rho) if rho > 0.0 else 0.0


def _pressure_function(p: float, rho_k: float, p_k: float, c_k: float, gamma: float):
    """Toro's f_K(p) (eq. 4.6/4.7) and its derivative (eq. 4.37)."""
    if p > p_k:
        # shock: the Rankine-Hugoniot jump
        a_k = 2.0 / ((gamma + 1.0) * rho_k)
        b_k = (gamma - 1.0) / (gamma + 1.0) * p_k
        root = math.sqrt(a_k / (p + b_k))
        return (p - p_k) * root, root * (1.0 - 0.5 * (p - p_k) / (b_k + p))
    # rarefaction: the isentropic relation
    ratio = p / p_k
    f = 2.0 * c_k / (gamma - 1.0) * (ratio ** ((gamma - 1.0) / (2.0 * gamma)) - 1.0)
    df = ratio ** (-(gamma + 1.0) / (2.0 * gamma)) / (rho_k * c_k)
    return f, df


def _initial_guess(left, right, c_left, c_right, gamma):
    """Toro's adaptive guess (sec. 9.5.1): PVRS, else two-rarefaction or two-shock.

    A good start matters only for speed and robustness; the root is the same.
    """
    rho_l, u_l, p_l = left
    rho_r, u_r, p_r = right
    p_min, p_max = min(p_l, p_r), max(p_l, p_r)
    # primitive-variable (linearised) estimate
    rho_bar = 0.5 * (rho_l + rho_r)
    c_bar = 0.5 * (c_left + c_right)
    p_pv = max(0.0, 0.5 * (p_l + p_r) - 0.5 * (u_r - u_l) * rho_bar * c_bar)
    if p_max / p_min <= 2.0 and p_min <= p_pv <= p_max:
        return p_pv
    if p_pv < p_min:
        # two-rarefaction approximation, exact when both waves are rarefactions
        z = (gamma - 1.0) / (2.0 * gamma)
        num = c_left + c_right - 0.5 * (gamma - 1.0) * (u_r - u_l)
        den = c_left / p_l**z + c_right / p_r**z
        return max(num / den, 0.0) ** (1.0 / z)
    # two-shock approximation
    g_l = math.sqrt(2.0 / ((gamma + 1.0) * rho_l) / (p_pv + (gamma - 1.0) / (gamma + 1.0) * p_l))
    g_r = math.sqrt(2.0 / ((gamma + 1.0) * rho_r) / (p_pv + (gamma - 1.0) / (gamma + 1.0) * p_r))
    return (g_l * p_l + g_r * p_r - (u_r - u_l)) / (g_l + g_r)


def _validate_state(name: str, state):
    rho, u, p = (float(v) for v in state)
    if not all(math.isfinite(v) for v in (rho, u, p)):
        raise ValueError(f"{name} state {state!r} is not finite")
    if rho < 0.0 or p < 0.0:
        raise ValueError(f"{name} state {state!r} has negative density or pressure")
    if (rho == 0.0) != (p == 0.0):
        raise ValueError(f"{name} state {state!r}: a vacuum needs rho = 0 and p = 0 together")
    return rho, u, p


def star_state(left, right, gamma: float = 5.0 / 3.0, tol: float = 1e-14, max_iter: int = 100) -> StarState:
    """Solve for the star region of the Riemann problem ``left | right``.

    left, right: (rho, u, p).  tol is the relative change of p* at which Newton stops.
    ``iterations`` in the result is 0 when the closed two-rarefaction form was exact.
    Raises RuntimeError if Newton does not converge in ``max_iter`` iterations.
    """
    if not gamma > 1.0:
        raise ValueError(f"gamma must be > 1, got {gamma}")
    rho_l, u_l, p_l = _validate_state("left", left)
    rho_r, u_r, p_r = _validate_state("right", right)
    c_l = _sound_speed(rho_l, p_l, gamma)
    c_r = _sound_speed(rho_r, p_r, gamma)
    g1 = 2.0 / (gamma - 1.0)

    if rho_l == 0.0 and rho_r == 0.0:
        raise ValueError("both states are vacuum: nothing to solve")
    if rho_l == 0.0 or rho_r == 0.0 or g1 * (c_l + c_r) <= u_r - u_l:
        # Vacuum: an initial vacuum state, or one generated by the data (pressure
        # positivity condition, Toro eq. 4.40, violated).  Only rarefactions then.
        tail_l = u_l + g1 * c_l if rho_l > 0.0 else math.nan
        tail_r = u_r - g1 * c_r if rho_r > 0.0 else math.nan
        if rho_l == 0.0:
            tail_l = tail_r  # the vacuum front moving into the left vacuum
        if rho_r == 0.0:
            tail_r = tail_l
        return StarState(
            p=0.0, u=math.nan, rho_star_left=0.0, rho_star_right=0.0,
            left_is_shock=False, right_is_shock=False,
            head_left=u_l - c_l if rho_l > 0.0 else math.nan, tail_left=tail_l,
            head_right=u_r + c_r if rho_r > 0.0 else math.nan, tail_right=tail_r,
            vacuum=True,
        )

    du = u_r - u_l
    p_min = min(p_l, p_r)
    f_l, _ = _pressure_function(p_min, rho_l, p_l, c_l, gamma)
    f_r, _ = _pressure_function(p_min, rho_r, p_r, c_r, gamma)
    iteration = 0
    if f_l + f_r + du >= 0.0:
        # f increases with p, so p* <= min(p_L, p_R): two rarefactions, for which the
        # two-rarefaction formula (Toro eq. 4.46) is exact.  Taking it here also avoids
        # Newton's trouble near vacuum, where f ~ p^((gamma-1)/(2 gamma)) is very steep.
        z = (gamma - 1.0) / (2.0 * gamma)
        p = ((c_l + c_r - 0.5 * (gamma - 1.0) * du) / (c_l / p_l**z + c_r / p_r**z)) ** (1.0 / z)
    else:
        # p* > min(p_L, p_R): Newton on the concave, increasing f, kept above p_min
        p = max(_initial_guess((rho_l, u_l, p_l), (rho_r, u_r, p_r), c_l, c_r, gamma), p_min)
        for iteration in range(1, max_iter + 1):
            f_l, df_l = _pressure_function(p, rho_l, p_l, c_l, gamma)
            f_r, df_r = _pressure_function(p, rho_r, p_r, c_r, gamma)
            residual = f_l + f_r + du
            p_new = max(p - residual / (df_l + df_r), p_min)
            change = abs(p_new - p) / (0.5 * (p_new + p))
            p = p_new
            # stop on a small step, or when f is zero to round-off (then steps only jitter)
            if change < tol or abs(residual) <= 8.0 * np.finfo(float).eps * (abs(f_l) + abs(f_r) + abs(du)):
                break
        else:
            raise RuntimeError(f"exact Riemann solver: Newton did not converge in {max_iter} iterations "
                               f"for left={left!r}, right={right!r}, gamma={gamma}")

    f_l, _ = _pressure_function(p, rho_l, p_l, c_l, gamma)
    f_r, _ = _pressure_function(p, rho_r, p_r, c_r, gamma)
    u = 0.5 * (u_l + u_r) + 0.5 * (f_r - f_l)  # Toro eq. 4.9

    gm = (gamma - 1.0) / (gamma + 1.0)
    kw = {}
    left_is_shock = p > p_l
    if left_is_shock:
        ratio = p / p_l
        rho_star_l = rho_l * (ratio + gm) / (gm * ratio + 1.0)  # eq. 4.50
        kw["shock_left"] = u_l - c_l * math.sqrt((gamma + 1.0) / (2.0 * gamma) * ratio + (gamma - 1.0) / (2.0 * gamma))
    else:
        rho_star_l = rho_l * (p / p_l) ** (1.0 / gamma)  # eq. 4.53
        kw["head_left"] = u_l - c_l
        kw["tail_left"] = u - c_l * (p / p_l) ** ((gamma - 1.0) / (2.0 * gamma))
    right_is_shock = p > p_r
    if right_is_shock:
        ratio = p / p_r
        rho_star_r = rho_r * (ratio + gm) / (gm * ratio + 1.0)  # eq. 4.57
        kw["shock_right"] = u_r + c_r * math.sqrt((gamma + 1.0) / (2.0 * gamma) * ratio + (gamma - 1.0) / (2.0 * gamma))
    else:
        rho_star_r = rho_r * (p / p_r) ** (1.0 / gamma)  # eq. 4.60
        kw["head_right"] = u_r + c_r
        kw["tail_right"] = u + c_r * (p / p_r) ** ((gamma - 1.0) / (2.0 * gamma))
    return StarState(p=p, u=u, rho_star_left=rho_star_l, rho_star_right=rho_star_r,
                     left_is_shock=left_is_shock, right_is_shock=right_is_shock,
                     iterations=iteration, **kw)


def _rarefaction_fan(xi, state, gamma, sign):
    """Inside a rarefaction fan (Toro eqs. 4.56 left, sign=+1; 4.63 right, sign=-1)."""
    rho_k, u_k, p_k = state
    c_k = _sound_speed(rho_k, p_k, gamma)
    gp, gm1 = gamma + 1.0, gamma - 1.0
    base = 2.0 / gp + sign * gm1 / (gp * c_k) * (u_k - xi)
    rho = rho_k * base ** (2.0 / gm1)
    u = 2.0 / gp * (sign * c_k + gm1 / 2.0 * u_k + xi)
    p = p_k * base ** (2.0 * gamma / gm1)
    return rho, u, p


def exact_riemann(xi, left, right, gamma: float = 5.0 / 3.0):
    """Exact solution (rho, u, p) at the similarity coordinate xi = (x - x0) / t.

    xi: scalar or array (units of velocity).  left, right: (rho, u, p) for x < x0 and
    x > x0.  Returns three float64 arrays of xi's shape.  In a vacuum region
    rho = p = 0 and u = NaN (the velocity of nothing is undefined).
    """
    xi = np.asarray(xi, dtype=np.float64)
    left = tuple(float(v) for v in left)
    right = tuple(float(v) for v in right)
    star = star_state(left, right, gamma)
    rho = np.full_like(xi, np.nan)
    u = np.full_like(xi, np.nan)
    p = np.full_like(xi, np.nan)

    def fill(mask, state):
        rho[mask], u[mask], p[mask] = state

    def fill_fan(mask, state, sign):
        # evaluated on the fan's points only: outside it the formulae are meaningless
        rho[mask], u[mask], p[mask] = _rarefaction_fan(xi[mask], state, gamma, sign)

    vacuum = (0.0, math.nan, 0.0)
    if star.vacuum:
        # the left wave rules up to its vacuum front, the right one from its own on
        left_side = xi < star.tail_left
        right_side = xi > star.tail_right
        fill(~left_side & ~right_side, vacuum)
        star_l = star_r = vacuum
    else:
        # the contact (at u*) separates the parts ruled by the left and the right wave
        left_side = xi <= star.u
        right_side = ~left_side
        star_l = (star.rho_star_left, star.u, star.p)
        star_r = (star.rho_star_right, star.u, star.p)

    if left[0] == 0.0:
        fill(left_side, vacuum)
    elif star.left_is_shock:
        fill(left_side & (xi < star.shock_left), left)
        fill(left_side & (xi >= star.shock_left), star_l)
    else:
        fill(left_side & (xi < star.head_left), left)
        fill_fan(left_side & (xi >= star.head_left) & (xi <= star.tail_left), left, +1.0)
        fill(left_side & (xi > star.tail_left), star_l)

    if right[0] == 0.0:
        fill(right_side, vacuum)
    elif star.right_is_shock:
        fill(right_side & (xi > star.shock_right), right)
        fill(right_side & (xi <= star.shock_right), star_r)
    else:
        fill(right_side & (xi > star.head_right), right)
        fill_fan(right_side & (xi <= star.head_right) & (xi >= star.tail_right), right, -1.0)
        fill(right_side & (xi < star.tail_right), star_r)
    return rho, u, p
