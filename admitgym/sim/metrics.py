"""Metrics of a rollout: the paper's statistics (Tables 2-4), contact losses and responsiveness.

- :func:`window_std`: the standard deviation (numpy, ddof = 0) of a signal over a time window, per column:
  Tables 2 and 3 (q, v, a, j are the controller's commands q_k, v_k, a_k, j_k; f_c is k_t c, the estimated
  motor torque of eq. (38a)).
- :func:`highpass_std`: Table 4: the signal through a 4th-order Butterworth high-pass at 15 Hz, applied
  forwards and backwards over the whole run (``scipy.signal.sosfiltfilt``, zero phase, so the window sees
  no filter delay), then the standard deviation over the window, per joint.
- :func:`contact_losses`: the number of contact-to-no-contact transitions after the first contact, on the
  per-tick contact flag (any gap counts, one tick included).
- :func:`separations` and :func:`bounces`: the lengths (ticks) of the no-contact runs after the first contact,
  and the number of them at least ``min_gap_ticks`` long: the bounces of the ensemble's claims, which ignore
  the few-tick gaps of a contact that chatters.
- :func:`physical_stats`: the fraction of ticks with any joint at its torque cap, the mean distance from the
  end effector to the hand's anchor and the largest hand force: the ensemble's physical validity checks.
- :func:`responsiveness`: over the free-motion ticks (before contact; period A of the hand; the whole guided
  circle), the RMS difference between the measured joint velocity actual_qd and the velocity of the ideal
  linear admittance eq. (5) driven by the same force estimate (rad/s, mean over the controlled joints), and
  the lag (s) that maximises their cross-correlation (0 to 100 ms).
- :func:`evaluate_rollout`: the summary the tuning environment scores.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy import signal

SIGNALS = ("q", "v", "a", "j", "f_c")


def window_mask(t: np.ndarray, window: tuple[float, float]) -> np.ndarray:
    """Ticks with window[0] <= t <= window[1]."""
    return (t >= window[0] - 1e-12) & (t <= window[1] + 1e-12)


def window_std(x: np.ndarray, t: np.ndarray, window: tuple[float, float]) -> np.ndarray:
    """Std of ``x`` (n,) or (n, m) over the window, per column (NaN if the window is empty)."""
    m = window_mask(t, window)
    x = np.asarray(x, dtype=float)
    if not m.any():
        return np.full(x.shape[1:], np.nan)
    return np.std(x[m], axis=0)


def highpass(x: np.ndarray, fs: float = 500.0, cutoff_hz: float = 15.0, order: int = 4) -> np.ndarray:
    """Zero-phase Butterworth high-pass (sosfiltfilt) along axis 0."""
    sos = signal.butter(order, cutoff_hz, btype="highpass", fs=fs, output="sos")
    x = np.asarray(x, dtype=float)
    if x.shape[0] <= 3 * (2 * len(sos) + 1):
        return x - x.mean(axis=0)
    return signal.sosfiltfilt(sos, x, axis=0)


def highpass_std(
    x: np.ndarray, t: np.ndarray, window: tuple[float, float], cutoff_hz: float = 15.0, fs: float = 500.0
) -> np.ndarray:
    """Table 4: std over the window of the 15 Hz high-passed signal, per column."""
    return window_std(highpass(x, fs, cutoff_hz), t, window)


def contact_losses(contact: np.ndarray) -> int:
    """Number of times contact is lost after the first contact."""
    c = np.asarray(contact, dtype=bool)
    hit = np.flatnonzero(c)
    if hit.size == 0:
        return 0
    c = c[hit[0] :]
    return int(np.sum(c[:-1] & ~c[1:]))


def separations(contact: np.ndarray) -> list[int]:
    """Lengths in ticks of the runs of no contact after the first contact, in order. A run still open at the
    end of the rollout is included with the length it has there. ``len(separations(c)) == contact_losses(c)``.
    """
    c = np.asarray(contact, dtype=bool)
    hit = np.flatnonzero(c)
    if hit.size == 0:
        return []
    c = c[hit[0] :]
    edges = np.diff(np.concatenate(([1], c.astype(np.int8), [1])))
    starts, ends = np.flatnonzero(edges == -1), np.flatnonzero(edges == 1)
    return [int(x) for x in ends - starts]


def bounces(contact: np.ndarray, min_gap_ticks: int) -> int:
    """Number of separations after the first contact that last at least ``min_gap_ticks`` ticks (a run of
    no contact still open at the end counts if it is that long already); ``bounces(c, 1) ==
    contact_losses(c)``."""
    if min_gap_ticks < 1:
        raise ValueError(f"min_gap_ticks must be at least 1, got {min_gap_ticks}")
    return sum(1 for g in separations(contact) if g >= min_gap_ticks)


def physical_stats(
    saturated: np.ndarray,
    ee: np.ndarray | None = None,
    anchor: np.ndarray | None = None,
    hand_force: np.ndarray | None = None,
) -> dict[str, float | None]:
    """Whether a run stayed physical: ``saturated_fraction``, the fraction of ticks with any joint's motor
    torque at its cap (``saturated`` (n, 6) bool); ``anchor_distance_mean``, the mean of |ee - anchor| (m)
    over the ticks the hand holds the arm (anchor not NaN; None if it never does); ``hand_force_max``, the
    largest |hand_force| (N; None without a hand force series)."""
    sat = np.asarray(saturated, dtype=bool)
    sat = sat.reshape(sat.shape[0], -1)
    out: dict[str, float | None] = {
        "saturated_fraction": float(np.any(sat, axis=1).mean()) if sat.shape[0] else 0.0,
        "anchor_distance_mean": None,
        "hand_force_max": None,
    }
    if ee is not None and anchor is not None:
        ee, anchor = np.asarray(ee, dtype=float), np.asarray(anchor, dtype=float)
        held = ~np.isnan(anchor).any(axis=1)
        if held.any():
            out["anchor_distance_mean"] = float(np.linalg.norm(ee[held] - anchor[held], axis=1).mean())
    if hand_force is not None:
        f = np.asarray(hand_force, dtype=float)
        out["hand_force_max"] = float(np.linalg.norm(f, axis=1).max()) if f.shape[0] else 0.0
    return out


def responsiveness(
    v_meas: np.ndarray, v_ideal: np.ndarray, free: np.ndarray, T: float = 0.002, max_lag_s: float = 0.1
) -> tuple[float, float]:
    """(RMS velocity error rad/s, lag s) of the measured velocity against the ideal admittance (see module)."""
    v_meas = np.atleast_2d(np.asarray(v_meas, dtype=float).T).T
    v_ideal = np.atleast_2d(np.asarray(v_ideal, dtype=float).T).T
    free = np.asarray(free, dtype=bool)
    if free.sum() < 2:
        return 0.0, 0.0
    e = v_meas[free] - v_ideal[free]
    err = float(np.mean(np.sqrt(np.mean(e * e, axis=0))))
    a, b = v_meas[free], v_ideal[free]
    n = a.shape[0]
    lags = range(min(round(max_lag_s / T), n - 2) + 1)
    score = [float(np.sum(a[lag:] * b[: n - lag])) for lag in lags]
    lag = float(np.argmax(score) * T) if any(s != 0 for s in score) else 0.0
    return err, lag


def table_stats(r: Any) -> dict[str, Any]:
    """{signal: std} over the rollout's window: q, v, a, j, f_c of the first controlled joint (Tables 2-3),
    f_c_hp per joint (Table 4, all six), contact_losses."""
    w = r.window
    j0 = r.joints[0]
    out: dict[str, Any] = {}
    for name in ("q", "v", "a", "j"):
        out[name] = float(window_std(getattr(r, name)[:, 0], r.t, w))
    out["f_c"] = float(window_std(r.f_c[:, j0], r.t, w))
    cutoff = r.settings.get("metrics.highpass_hz", 15.0)
    out["f_c_hp"] = [float(x) for x in highpass_std(r.f_c, r.t, w, cutoff)]
    out["contact_losses"] = contact_losses(r.contact)
    return out


def evaluate_rollout(r: Any) -> dict[str, Any]:
    """The summary of one rollout.

    - ``vibration``: the 15 Hz high-pass std of f_c (Nm) over the statistics window (contact: from first
      contact; hand: period B; circle: the guided motion), averaged over the controlled joints.
    - ``responsiveness`` (rad/s, lower is better) and ``lag`` (s): see :func:`responsiveness`.
    - ``contact_losses``: bounces after first contact.
    - ``violations``: ticks at which any motor torque sat at its cap.
    """
    cutoff = r.settings.get("metrics.highpass_hz", 15.0)
    hp = highpass_std(r.f_c[:, r.joints], r.t, r.window, cutoff)
    err, lag = responsiveness(r.qd_meas[:, r.joints], r.v_ideal, r.free)
    return {
        "vibration": float(np.mean(hp)),
        "responsiveness": err,
        "lag": lag,
        "contact_losses": contact_losses(r.contact),
        "violations": int(np.any(r.saturated, axis=1).sum()),
    }
