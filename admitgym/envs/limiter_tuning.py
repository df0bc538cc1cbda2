"""``admitgym/LimiterTuning-v0``: choose the jerk limiter (J, Js, Jy, H) for one contact episode."""

from __future__ import annotations

from pathlib import Path
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from admitgym.control.params import LimiterParams
from admitgym.envs.action import N_ACTION
from admitgym.envs.context import CONTEXT_KEYS, SCENARIOS, Context, apply_calibration, context_set, load_env_config
from admitgym.envs.scoring import ReferenceCache, RewardWeights, reward_terms, rollout_metrics
from admitgym.envs.space import action_map


class LimiterTuningEnv(gym.Env):
    """
    ## Description

    Tuning the acceleration-dependent jerk limiter of the admittance controller eq. (28) for a UR3e with a
    dead-time speedJ servo. One episode is one scenario rollout in the MuJoCo twin (``admitgym.sim``): the
    agent sees the episode's context, acts once with a parameter set, the twin runs the scenario with the
    controller cP and those parameters, and the episode ends with a reward for low vibration and high
    responsiveness. It is a contextual bandit: the policy maps a robot's measurable context to a profile.

    ## Action Space

    ``Box(-1, 1, (4,), float32)`` (``(4 n,)`` with ``per_joint=True``: one set per controlled joint, for the
    six-joint circle scenario), mapped log-linearly to (J, Js, Jy, H) by :class:`admitgym.envs.action.ActionMap`:

    | index | parameter | range (Table 1's A, P, T) |
    |-------|-----------|---------------------------|
    | 0 | J (rad/s^3) | [1.001, 20] x A / (P + T) = [294, 5882] |
    | 1 | Js / J | [1.02, 20] |
    | 2 | Jy / J | [0.005, 0.98] |
    | 3 | H P | [1.02, 500] |

    Every action in the box gives Jy < J < Js and eq. (32) (P >= A/J - T, H >= 1/P) with the fixed M, B, K,
    V, A, P, T of ``base_params`` (Table 1). Actions outside the box are clipped. Table 1 sits on this box's
    edge (x[0] = -0.987: J's floor A / (P + T) binds).

    ``action_space="wide"`` maps the same box to the tuners' one search space instead
    (:class:`admitgym.envs.space.WideMap`, u = (x + 1) / 2): J on [100, 6000] with P raised below Table 1's
    floor to keep eq. (32), Jy / J, h = H T / (1 + H T) and the knee Js / H; Table 1 is interior
    (x = (-0.46, 0.14, 0.69, -0.79)). ``info["params"]`` then carries the episode's P too.

    ## Observation Space

    ``Box(0, 5, (9,), float32)``, the context, as a person can measure it on their robot:

    | index | observation | unit / scaling |
    |-------|-------------|----------------|
    | 0 | speedJ dead time (``admitgym identify``) | s / 0.01 |
    | 1 | servo bandwidth (``admitgym identify``) | Hz / 30 |
    | 2-4 | contact stiffness class: soft, medium, stiff (one-hot) | - |
    | 5 | payload at the flange | kg |
    | 6-8 | scenario: contact, hand, circle (one-hot) | - |

    ## Rewards

    ``r = -(w_v ln(vib / vib_paper) + w_r ln(resp / resp_paper)) - w_h max(0, ln(resp / resp_paper) - ln(1 + m))
    - w_c losses - w_x violations / 50``, where ``_paper`` is the Table 1 profile (cP) on the same context, twin
    and noise seed (common random numbers), so Table 1 scores 0 less its own penalties, and the log terms'
    mean over contexts is minus the log of the geometric-mean ratio, the one aggregation rule of the evaluation
    (:mod:`admitgym.evaluation.episodes`). ``vib`` is ``vibration`` and ``resp`` the scenario's ``response`` below. The
    hinge (w_h = 10, margin m = 0.10: :class:`~admitgym.envs.scoring.RewardWeights` ``response_hinge``,
    ``response_margin``) makes responsiveness a constraint-like term, matching the verdict's non-inferiority
    margin: up to 10 % slower than Table 1 costs only the log term, beyond it the lag is steeply penalised, so
    vibration cannot be bought with a sluggish arm. ``info`` holds every term (``reward_vibration``,
    ``reward_responsiveness``, ``reward_response_hinge``, ``reward_contact_loss``, ``reward_violation``), the
    ratios (``vibration_ratio``, ``responsiveness_ratio`` and their logs), the raw ``metrics``, the
    ``reference`` metrics, the context and the resulting ``params``. The attribute ``simulated_episodes``
    counts the scenario rollouts the environment has run: 1 per step, plus 1 when Table 1's reference on
    the step's context was not cached yet (the tuners count both in their budget).

    With ``per_joint=True`` (one set per joint, the six-joint circle) each joint is judged on its own: the two
    log terms are the means over the controlled joints of each joint's log-ratio (vibration:
    ``vibration_joints``; response: ``lag_error_joints``), the hinge the mean of each joint's excess, and a
    second hinge ``reward_joint_vibration_hinge`` (weight 10) on each joint's vibration beyond the same 10 %
    (:func:`admitgym.envs.scoring.reward_terms`), as the evaluation and the verdict (rule 6) judge such a
    profile.

    ## Metrics (``info["metrics"]``; :func:`admitgym.sim.metrics.evaluate_rollout`)

    - ``vibration`` (all scenarios; the shaking in contact or while held, the paper's Tables 2-4): the 15 Hz
      high-pass std of the true motor torque over the statistics window (Nm).
    - ``vibration_measured``: the same of the measured k_t c, what the robot can observe (Nm);
      ``noise_floor``: the same of k_t c minus the true torque, the part of it that is current noise (Nm).
    - ``impact_ratio`` (contact; the knock at the impact): the peak of the contact part of the 15 Hz
      low-passed torque after first contact, max |tau_lp - tau_pre|, over the contact torque step
      |f_ss - tau_pre|, with f_ss the steady torque (median over the window's last 0.5 s) and tau_pre the
      pre-contact torque (median over the 0.1 s before first contact: gravity and the free-motion torque,
      which would dilute the ratio). 1 for a step, 1.5 for a 50 % overshoot.
    - ``force_iae_s`` (contact; how fast the force settles on the wall, the contact ``response``): the
      integral of |tau_lp - f_ss| from first contact to the window's end over |f_ss - tau_pre| (s): the time
      constant of a first-order approach, 0 for a step; threshold-free, so a rare late excursion adds only its
      area instead of resetting a settling time.
    - ``settling_s`` (contact; reported, not scored): the time from first contact until the low-passed torque
      stays within max(20 %, 0.5 Nm) of the steady torque (s): the last exit from that band.
    - ``contact_losses`` (contact; "cN bounced off the pole"): contact-to-no-contact transitions after first
      contact.
    - ``lag_error`` (hand, free motion; how heavily the arm follows the hand): the RMS, over the free-motion
      ticks, of the 5 Hz low-passed joint velocity minus the low-passed velocity of the ideal admittance
      eq. (5) on the same force (rad/s); the low-pass keeps vibration out of the lag.
      ``tracking_lag_s``, ``gain``, ``gain_error``: the cross-correlation delay (0-200 ms) of those two
      signals, the least-squares gain of the delayed fit, and abs(gain - 1).
    - ``response``: the scenario's responsiveness, lower is better: ``force_iae_s`` (contact) or
      ``lag_error`` (hand, circle); ``response_kind`` names it.
    - ``violations`` (all): ticks at which any motor torque sat at its cap.
    - ``responsiveness``, ``lag`` (kept for old result files): the unfiltered RMS velocity error and lag
      against eq. (5) in free motion.

    Floors of the ratios: 1e-3 Nm (vibration), 0.01 s (force IAE), 0.02 s (settling), 1e-4 rad/s (lag error);
    the contact torque step is floored at 0.05 Nm.

    ## Starting State

    ``reset(seed=...)`` draws a context from the ``train`` (or ``context_set``) values of the environment
    config (``configs/envs/limiter_tuning.yaml``) with ``self.np_random``, and (when the config's ``unknowns``
    has ``twins`` > 0) which of that many twins, drawn once from the ensemble's ranges
    (``configs/twin/ensemble.yaml``), the episode runs on: the unknowns the agent does not observe (friction,
    gear compliance, armature, the pole's mode, noise, the hand's impedance) are randomised over the same
    ranges the paper's claims are reported over. The twin starts at rest in the scenario's initial pose; the
    sensor-noise seed is derived from the context (the drawn twin included).

    ## Episode End

    Every episode terminates after its single step (``terminated=True``); it is never truncated.

    ## Arguments

    | argument | default | meaning |
    |---|---|---|
    | ``config`` | ``configs/envs/limiter_tuning.yaml`` | YAML with scenarios, episode overrides, context sets |
    | ``context_set`` | ``"train"`` | which context set to draw from (``"heldout"`` for evaluation) |
    | ``scenarios`` | from the config | restrict the drawn scenarios, e.g. ``["contact"]`` |
    | ``context`` | ``None`` | a fixed :class:`~admitgym.envs.context.Context` (no randomisation) |
    | ``per_joint`` | ``False`` | one parameter set per controlled joint (action shape (4 n,)) |
    | ``n_joints`` | 1 (6 if per_joint) | controlled joints the action spans |
    | ``weights`` | all 1.0 | :class:`~admitgym.envs.scoring.RewardWeights` or a dict of its fields |
    | ``base_params`` | Table 1 | the fixed M, B, K, V, A, P, T |
    | ``episode_overrides`` | from the config | scenario overrides per scenario (e.g. shorter durations) |
    | ``calibration`` | ``None`` | an ``admitgym identify`` file: its dead time, bandwidth, A* replace the drawn |
    | ``action_space`` | ``"box"`` | ``"wide"``: the tuners' search space (:mod:`admitgym.envs.space`) |
    | ``render_mode`` | ``None`` | ``"rgb_array"``: MuJoCo's offscreen renderer (``MUJOCO_GL=egl`` headless) |
    | ``twin_draw`` | ``None`` | (count, seed): draw the twins so instead of the config's (held-out evaluation) |

    ## Version History

    * v0: first version. Issue 11 (same id, documented change): the reward became log-ratios of vibration
      and the scenario's ``response`` (settling time or low-passed lag error instead of the unfiltered free-motion
      velocity error), violations are no longer capped at 1, and the metrics table above was added. Then the
      contact ``response`` became the force IAE ``force_iae_s`` (the settling time, a last exit from a band,
      followed rare late excursions), and the impact ratio the contact part of the torque over the contact step;
      the response hinge (``reward_response_hinge``) was added, since with the log terms alone a tuner traded
      lag for vibration one for one. The ``action_space`` argument (default ``"box"``, unchanged) and the
      ``simulated_episodes`` counter were added.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(
        self,
        config: str | Path | None = None,
        context_set: str = "train",
        scenarios: list[str] | None = None,
        context: Context | None = None,
        per_joint: bool = False,
        n_joints: int | None = None,
        weights: RewardWeights | dict[str, float] | None = None,
        base_params: LimiterParams | None = None,
        episode_overrides: dict[str, dict[str, Any]] | None = None,
        calibration: str | Path | None = None,
        action_space: str = "box",
        render_mode: str | None = None,
        render_size: tuple[int, int] = (480, 640),
        twin_draw: tuple[int, int] | None = None,
    ) -> None:
        cfg = load_env_config(config)
        if twin_draw is not None and (cfg.get("unknowns") or {}).get("twins"):
            # another draw of the same unknowns (e.g. the held-out evaluation's twins): (count, seed)
            cfg = {**cfg, "unknowns": {**cfg["unknowns"], "twins": int(twin_draw[0]), "seed": int(twin_draw[1])}}
        from admitgym.sim.calibration import calibration_overrides

        self._contexts = apply_calibration(_context_set(cfg, context_set, scenarios), calibration)
        cal = calibration_overrides(calibration)
        # the calibration's servo values go to the contexts; everything else it fixed holds in every episode
        self._calibration = {k: v for k, v in cal.items() if k not in CONTEXT_KEYS}
        self._twin_values, self._twin_unknowns = _draw_twins(cfg.get("unknowns"), fixed=[*CONTEXT_KEYS, *cal])
        self._twin_overrides: dict[tuple[int, str], dict[str, Any]] = {}
        self.fixed_context = context
        self.per_joint = bool(per_joint)
        self.n_joints = int(n_joints if n_joints is not None else (6 if per_joint else 1))
        self.weights = weights if isinstance(weights, RewardWeights) else RewardWeights(**(weights or {}))
        self.base_params = base_params or LimiterParams.paper()
        self.episode_overrides = (
            dict(cfg.get("episode_overrides") or {}) if episode_overrides is None else episode_overrides
        )
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        self.render_mode = render_mode
        self.render_size = render_size
        self.action_space_name = action_space
        self.action_map = action_map(action_space)
        n_act = N_ACTION * (self.n_joints if self.per_joint else 1)
        self.action_space = spaces.Box(-1.0, 1.0, (n_act,), dtype=np.float32)
        self.observation_space = spaces.Box(0.0, 5.0, (9,), dtype=np.float32)
        self.references = ReferenceCache()
        self.simulated_episodes = 0  # scenario rollouts run: steps and Table 1 references (see Rewards)
        self.context: Context | None = None
        self._last_rollout = None
        self._renderer = None

    # -- helpers ---------------------------------------------------------------------------------
    def params_for(self, action: np.ndarray) -> LimiterParams:
        """The limiter parameters an action gives (see Action Space)."""
        n = self.n_joints if self.per_joint else 1
        return self.action_map.to_params(np.asarray(action, dtype=float), self.base_params, n)

    @property
    def n_twins(self) -> int:
        """How many twins the environment draws its episodes' unknowns from (0: the nominal twin only)."""
        return len(self._twin_values)

    def twin_overrides(self, context: Context) -> dict[str, Any]:
        """The scenario overrides of the context's drawn twin (its unknowns: friction, gear, armature, ...)."""
        if context.twin < 0 or not self._twin_values:
            return {}
        if context.twin >= len(self._twin_values):
            raise ValueError(f"context.twin = {context.twin}: the environment has {len(self._twin_values)} twins")
        key = (context.twin, context.scenario)
        if key not in self._twin_overrides:
            from admitgym.sim.scenario import load_scenario

            sc = load_scenario(context.scenario, self._calibration)
            self._twin_overrides[key] = self._twin_unknowns.overrides(self._twin_values[context.twin], sc)
        return self._twin_overrides[key]

    def overrides_for(self, context: Context) -> dict[str, Any]:
        return {
            **self._calibration,
            **self.twin_overrides(context),
            **dict(self.episode_overrides.get(context.scenario, {}) or {}),
        }

    # -- Gymnasium API ---------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        if options and "context" in options:
            ctx = options["context"]
            self.context = ctx if isinstance(ctx, Context) else Context(**ctx)
        elif self.fixed_context is not None:
            self.context = self.fixed_context
        else:
            self.context = self._contexts.sample(self.np_random, self.n_twins)
        self._last_rollout = None
        return self.context.observation(), {"context": self.context.to_dict()}

    def step(self, action: np.ndarray):
        if self.context is None:
            raise RuntimeError("call reset() before step()")
        params = self.params_for(action)
        ctx = self.context
        ov = self.overrides_for(ctx)
        metrics = rollout_metrics(ctx, params, "cP", ov, keep_rollout=self.render_mode is not None)
        self._last_rollout = metrics.pop("rollout", None)
        misses = self.references.misses
        ref = self.references.get(ctx, ov)
        terms = reward_terms(metrics, ref, self.weights, per_joint=self.per_joint)
        info = {
            **terms,
            "metrics": metrics,
            "reference": {k: v for k, v in ref.items() if k != "rollout"},
            "context": ctx.to_dict(),
            "params": params.to_dict(),
        }
        self.simulated_episodes += 1 + self.references.misses - misses
        return ctx.observation(), float(terms["reward"]), True, False, info

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        import mujoco

        from admitgym.sim.scenario import load_scenario
        from admitgym.sim.twin import Twin

        ctx = self.context or Context()
        twin = Twin(load_scenario(ctx.scenario, {**self.overrides_for(ctx), **ctx.overrides()}))
        if self._last_rollout is not None:  # show the arm where the episode ended
            q = self._last_rollout.q_meas[-1]
            twin._set_q(twin.data, q)
        mujoco.mj_forward(twin.model, twin.data)
        if self._renderer is None:
            h, w = self.render_size
            self._renderer = mujoco.Renderer(twin.model, height=h, width=w)
        cam = mujoco.MjvCamera()
        cam.lookat[:] = [0.0, 0.0, 0.25]
        cam.distance, cam.azimuth, cam.elevation = 1.3, 135.0, -25.0
        self._renderer.update_scene(twin.data, camera=cam)
        return self._renderer.render()

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def _draw_twins(spec: dict[str, Any] | None, fixed: list[str]) -> tuple[list[dict[str, float]], Any]:
    """The environment's twins: ``spec['twins']`` draws (seed ``spec['seed']``) of the unknowns in
    ``spec['config']`` (the ensemble's ranges, configs/twin/ensemble.yaml), less the keys in ``fixed``."""
    if not spec or not spec.get("twins"):
        return [], None
    from admitgym.paths import resolve_config
    from admitgym.sim.unknowns import load_unknowns

    path = spec.get("config")
    unknowns = load_unknowns(resolve_config(path, "twin") if path else None).without(fixed)
    _, values = unknowns.draw(int(spec["twins"]), int(spec.get("seed", 0)))
    return values, unknowns


def _context_set(cfg: dict[str, Any], name: str, scenarios: list[str] | None):
    if scenarios is not None:
        bad = [s for s in scenarios if s not in SCENARIOS]
        if bad:
            raise ValueError(f"scenarios: {bad} not among {list(SCENARIOS)}")
        cfg = {**cfg, "scenarios": list(scenarios)}
    return context_set(cfg, name)
