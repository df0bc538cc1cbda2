"""Describing function of the controller, eq. (33)-(36), and harmonic balance, eq. (37).

The controller is driven with f_k = U cos(k omega T) (eq. 33); after the transient, eq. (34) gives

    Psi(U, omega) = sum_k q_k (cos(k omega T) - j sin(k omega T)) / (U sum_k cos(k omega T)^2)

over whole periods. Many (U, omega) pairs run at once as one batch of independent robots. For small U
it equals the linear admittance 1 / (K - M omega^2 + j B omega) (eq. 35); with limits, |Psi| falls as U
grows (eq. 36). In contact with an environment of stiffness K_e (Nm/rad) through a plant P(j omega)
from position command to position, an oscillation (U, omega) persists where K_e P(j omega) Psi(U, omega)
= -1 (eq. 37); by (36) it is a stable limit cycle where the loop gain falls through 1 as U grows.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from admitgym.control.admittance import BatchAdmittanceController, _check_variant
from admitgym.control.params import LimiterParams

Plant = Callable[[np.ndarray], np.ndarray]


def linear_admittance(params: LimiterParams, omega: np.ndarray | float) -> np.ndarray:
    """Eq. (35): 1 / (K - M omega^2 + j B omega) (rad/Nm) for scalar parameters; omega in rad/s."""
    p = params.joint(0)
    w = np.asarray(omega, dtype=float)
    return 1.0 / (p.K - p.M * w**2 + 1j * p.B * w)


def describing_function(
    params: LimiterParams,
    amplitudes: Sequence[float] | np.ndarray,
    omegas: Sequence[float] | np.ndarray,
    variant: str = "cP",
    transient_s: float = 3.0,
    min_window_s: float = 1.0,
) -> np.ndarray:
    """Psi(U, omega) of eq. (34), shape (len(amplitudes), len(omegas)); U in Nm, omega in rad/s.

    Each pair runs ``transient_s`` seconds (at least three periods) that are discarded, then is measured
    over a whole number of periods spanning at least ``min_window_s`` seconds.
    """
    _check_variant(variant)
    p = params.joint(0)
    T = p.T
    U = np.atleast_1d(np.asarray(amplitudes, dtype=float))
    W = np.atleast_1d(np.asarray(omegas, dtype=float))
    if (U <= 0).any() or not np.isfinite(U).all():
        raise ValueError(f"amplitudes U must be positive and finite (Nm), got {U.tolist()}")
    if (W <= 0).any() or not np.isfinite(W).all():
        raise ValueError(f"omegas must be positive and finite (rad/s), got {W.tolist()}")
    nyquist = np.pi / T
    if (W >= nyquist).any():
        raise ValueError(f"omegas must lie below the Nyquist frequency pi/T = {nyquist:.4g} rad/s")
    period_steps = 2 * np.pi / (W * T)
    n_periods = np.maximum(1, np.ceil(min_window_s / (period_steps * T)))
    window = np.round(n_periods * period_steps).astype(int)  # samples in the measuring window, per omega
    start = int(np.ceil(max(transient_s / T, 3 * period_steps.max())))
    n_steps = start + int(window.max())

    uu, ww = np.meshgrid(U, W, indexing="ij")
    uu, ww = uu.ravel(), ww.ravel()
    nb = uu.size
    ctrl = BatchAdmittanceController(p, variant=variant, n_joints=1, batch_size=nb)
    ctrl.reset(np.zeros((nb, 1)), np.zeros((nb, 1)))
    zero = np.zeros((nb, 1))
    wT = (ww * T)[:, None]
    amp = uu[:, None]
    q_hist = np.empty((n_steps - start, nb))
    for k in range(n_steps):
        q = ctrl.step(amp * np.cos(k * wT), zero)
        if k >= start:
            q_hist[k - start] = q[:, 0]
    win = np.tile(window, U.size)  # per robot, matching the ravel order of the meshgrid (U major)
    k_idx = np.arange(start, n_steps)[:, None]
    phase = k_idx * (ww * T)[None, :]
    # keep the last `win` samples of each robot
    mask = (n_steps - k_idx) <= win[None, :]
    c, s = np.cos(phase), np.sin(phase)
    num = ((q_hist * (c - 1j * s)) * mask).sum(axis=0)
    den = uu * ((c**2) * mask).sum(axis=0)
    return (num / den).reshape(U.size, W.size)


def discrete_linear_admittance(params: LimiterParams, omega: np.ndarray | float) -> np.ndarray:
    """The exact frequency response of eq. (17) (the linear variant at time step T), p_d = 0.

    D q_k = (2M + BT) q_{k-1} - M q_{k-2} + T^2 f_k with D = M + BT + KT^2; it tends to eq. (35) as omega T -> 0.
    """
    p = params.joint(0)
    T = p.T
    z1 = np.exp(-1j * np.asarray(omega, dtype=float) * T)
    D = p.M + p.B * T + p.K * T * T
    return T * T / (D - (2 * p.M + p.B * T) * z1 + p.M * z1**2)


def dead_time_first_order(dead_time_s: float, bandwidth_hz: float) -> Plant:
    """P(j omega) = exp(-j omega tau) / (1 + j omega / (2 pi f_b)): dead time times a first-order servo."""
    if dead_time_s < 0 or bandwidth_hz <= 0:
        raise ValueError(f"need dead_time_s >= 0 and bandwidth_hz > 0, got {dead_time_s}, {bandwidth_hz}")
    wb = 2 * np.pi * bandwidth_hz

    def plant(omega: np.ndarray) -> np.ndarray:
        w = np.asarray(omega, dtype=float)
        return np.exp(-1j * w * dead_time_s) / (1 + 1j * w / wb)

    return plant


@dataclass(frozen=True)
class LimitCycle:
    """A solution of eq. (37): force amplitude U (Nm), angular frequency omega (rad/s), and stability."""

    amplitude: float
    omega: float
    stable: bool
    position_amplitude: float  # U |Psi| (rad): the amplitude of the command q

    @property
    def frequency_hz(self) -> float:
        return self.omega / (2 * np.pi)


@dataclass(frozen=True)
class HarmonicBalance:
    """The result of :func:`harmonic_balance`."""

    limit_cycles: tuple[LimitCycle, ...]
    linear_stable: bool  # whether the loop without limits (eq. 5) is stable
    amplitudes: np.ndarray
    omegas: np.ndarray
    psi: np.ndarray  # describing function on the grid, shape (len(amplitudes), len(omegas))
    loop_gain: np.ndarray  # -Re(K_e P Psi) at the phase crossover, per amplitude (nan where none)
    crossover_omega: np.ndarray  # omega where Im(K_e P Psi) = 0 with Re < 0, per amplitude (nan where none)


def _phase_crossover(L: np.ndarray, W: np.ndarray) -> tuple[float, float]:
    """The lowest omega where L crosses the negative real axis, and -Re(L) there (nan, nan if none)."""
    im = L.imag
    for i in range(len(W) - 1):
        if im[i] == 0 or np.sign(im[i]) != np.sign(im[i + 1]):
            t = im[i] / (im[i] - im[i + 1]) if im[i] != im[i + 1] else 0.0
            re = L.real[i] + t * (L.real[i + 1] - L.real[i])
            if re < 0:
                lw = np.log(W[i]) + t * (np.log(W[i + 1]) - np.log(W[i]))
                return float(np.exp(lw)), float(-re)
    return float("nan"), float("nan")


def harmonic_balance(
    params: LimiterParams,
    plant: Plant,
    env_stiffness: float,
    variant: str = "cP",
    amplitudes: Sequence[float] | np.ndarray | None = None,
    omegas: Sequence[float] | np.ndarray | None = None,
) -> HarmonicBalance:
    """Predicted limit cycles of eq. (37) for an environment of stiffness ``env_stiffness`` (Nm/rad).

    ``plant`` maps omega (rad/s) to P(j omega). The grids default to U in K_e [1e-6, 1] Nm (position
    amplitudes up to about a radian) and omega in [2 pi 0.3, 2 pi 100] rad/s; each limit cycle is located by
    interpolation on that grid, at the lowest phase crossover (where the loop gain is largest).
    """
    if not np.isfinite(env_stiffness) or env_stiffness <= 0:
        raise ValueError(f"env_stiffness must be positive (Nm/rad), got {env_stiffness!r}")
    U = env_stiffness * np.geomspace(1e-6, 1.0, 49) if amplitudes is None else np.asarray(amplitudes, dtype=float)
    W = np.geomspace(2 * np.pi * 0.3, 2 * np.pi * 100, 90) if omegas is None else np.asarray(omegas, dtype=float)
    # Linear loop: stable if the loop gain is below one at every phase crossover (a dense analytic grid).
    wd = np.geomspace(W[0], W[-1], 4000)
    Llin = env_stiffness * plant(wd) * linear_admittance(params, wd)
    crossings = np.flatnonzero(np.sign(Llin.imag[:-1]) != np.sign(Llin.imag[1:]))
    linear_stable = not any(Llin.real[i] < -1 for i in crossings)
    if variant == "linear":
        psi = np.broadcast_to(linear_admittance(params, W), (U.size, W.size)).copy()
    else:
        psi = describing_function(params, U, W, variant=variant)
    L = env_stiffness * plant(W)[None, :] * psi
    wc = np.full(U.size, np.nan)
    gain = np.full(U.size, np.nan)
    for i in range(U.size):
        wc[i], gain[i] = _phase_crossover(L[i], W)
    cycles = []
    if variant != "linear":
        for i in range(U.size - 1):
            g0, g1 = gain[i] - 1.0, gain[i + 1] - 1.0
            if np.isnan(g0) or np.isnan(g1) or np.sign(g0) == np.sign(g1) or g0 == g1:
                continue
            t = g0 / (g0 - g1)
            lu = np.log(U[i]) + t * (np.log(U[i + 1]) - np.log(U[i]))
            lw = np.log(wc[i]) + t * (np.log(wc[i + 1]) - np.log(wc[i]))
            mag = np.interp(lw, np.log(W), np.abs(psi[i]))
            u_star = float(np.exp(lu))
            cycles.append(
                LimitCycle(
                    amplitude=u_star,
                    omega=float(np.exp(lw)),
                    stable=bool(g1 < g0),  # loop gain falls through 1 as U grows: eq. (36)
                    position_amplitude=float(u_star * mag),
                )
            )
    return HarmonicBalance(
        limit_cycles=tuple(cycles),
        linear_stable=bool(linear_stable),
        amplitudes=U,
        omegas=W,
        psi=psi,
        loop_gain=gain,
        crossover_omega=wc,
    )
