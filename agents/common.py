"""Shared pieces of the tuners: the training config, the run directory, seeding and the episode history.

A run directory holds, for every method:

* ``run.json``: method, the full config, its sha256 ``config_hash`` (of the canonical JSON), seed, episodes,
  code version, start and finish times (UTC, ISO 8601) and the wall time in s; with ``env.calibration``, also
  ``calibration``: ``{path, sha256, servo}`` of that file (:func:`admitgym.sim.calibration.calibration_record`);
* ``history.csv``: one row per simulated episode (:data:`HISTORY_COLUMNS`);
* ``best.json``: ``{"params": LimiterParams.to_dict(), "action": [4 floats], "reward": float, "method": str,
  ...}``, the best parameter set the method found.

RL runs also hold ``model.zip``, ``checkpoints/`` and ``tb/`` (TensorBoard).
"""

from __future__ import annotations

import csv
import io
import json
import random
import time
from collections.abc import Iterable, Mapping
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np

from admitgym.configio import config_hash, merge_defaults, read_yaml, write_atomic
from admitgym.configio import write_json_atomic as write_json
from admitgym.errors import ConfigError
from admitgym.paths import config_dir, resolve_config

METHODS = ("random", "cmaes", "ppo", "sac", "optuna")
#: what an Optuna study searches (agents/study_space.py): one parameter set, or a two-mode schedule
SCHEDULES = ("none", "two_mode")
#: how a run's n_envs environments step: the native batched vector environment, or a SubprocVecEnv
VECTOR_MODES = ("native", "subproc")
TRAIN_CONFIG_DIR = config_dir("train")

HISTORY_COLUMNS = (
    "episode", "reward", "vibration_ratio", "responsiveness_ratio", "contact_losses", "violations",
    "J", "Js", "Jy", "H", "scenario", "dead_time", "bandwidth_hz", "stiffness_class", "pole_stiffness", "payload",
)  # fmt: skip

# Every key a training config may have, with its default. ``None`` means "the environment's default".
# gamma: every episode is one step and terminates, so the return is the reward whatever gamma is; 0.0 makes
# that explicit (the value function then learns the expected reward of the context).
DEFAULTS: dict[str, Any] = {
    "algo": "ppo",
    "seed": 0,
    "episodes": 1000,
    "n_envs": 2,
    # how the n_envs environments run: "native" (one batched LimiterTuningVectorEnv in this process, its
    # episodes in lockstep on the batched twin) or "subproc" (a SubprocVecEnv of single environments)
    "vector": "native",
    "checkpoint_every": 200,
    "env": {
        "config": None,
        "context_set": "train",
        "scenarios": None,
        "weights": None,
        "episode_overrides": None,
        "calibration": None,
        "action_space": None,
        "per_joint": None,
    },
    "ppo": {
        "n_steps": 32,
        "batch_size": 32,
        "n_epochs": 10,
        "learning_rate": 3.0e-4,
        "ent_coef": 0.0,
        "gamma": 0.0,
        "gae_lambda": 1.0,
        "clip_range": 0.2,
        "log_std_init": -0.5,
        "net_arch": [64, 64],
    },
    "sac": {
        "learning_rate": 3.0e-4,
        "batch_size": 64,
        "buffer_size": 100000,
        "learning_starts": 64,
        "train_freq": 1,
        "gradient_steps": 1,
        "gamma": 0.0,
        "tau": 0.005,
        "ent_coef": "auto",
        "net_arch": [64, 64],
    },
    "random": {"repeats": 1, "center": None, "radius": 0.2, "common": False},
    # cmaes.repeats: the common contexts every candidate of a generation is scored on; cmaes.restarts: IPOP
    # restarts (population doubled each time) when a run converges before the budget is spent
    "cmaes": {"sigma0": 0.3, "popsize": 8, "repeats": 4, "x0": "table1", "maxstd": 0.5, "restarts": 0},
    # agents/optuna_tuner.py: every trial on the same `contexts` training contexts, `batch` trials at a time
    "optuna": {
        "sampler": "nsga2",
        "population": 16,
        "contexts": 8,
        "batch": 4,
        "storage": None,
        "study_name": None,
        "schedule": "none",
        "response_bound": 1.10,
    },
    # agents/selection.py: every tuner's `top` candidates re-scored on `contexts` common training contexts
    "selection": {"top": 4, "contexts": 8},
}


# -- config -------------------------------------------------------------------------------------------
def _int(cfg: Mapping[str, Any], key: str, lo: int, where: str = "") -> None:
    v = cfg[key]
    if isinstance(v, bool) or not isinstance(v, int) or v < lo:
        raise ConfigError(f"config: {where}{key} must be an integer >= {lo}, got {v!r}")


def _num(cfg: Mapping[str, Any], key: str, where: str, positive: bool = False) -> None:
    v = cfg[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v) or v < 0 or (positive and v == 0):
        raise ConfigError(f"config: {where}{key} must be a number {'>' if positive else '>='} 0, got {v!r}")


def validate_config(data: Mapping[str, Any] | None) -> dict[str, Any]:
    """The full config (defaults filled in) of a training config mapping; ConfigError naming a bad key."""
    if data is None:
        data = {}
    if not isinstance(data, Mapping):
        raise ConfigError("config: must be a YAML mapping")
    cfg = merge_defaults(DEFAULTS, data, "", "config")
    if cfg["algo"] not in ("ppo", "sac"):
        raise ConfigError(f"config: algo must be 'ppo' or 'sac', got {cfg['algo']!r}")
    _int(cfg, "seed", 0)
    _int(cfg, "episodes", 1)
    _int(cfg, "n_envs", 1)
    if cfg["vector"] not in VECTOR_MODES:
        raise ConfigError(f"config: vector must be one of {list(VECTOR_MODES)}, got {cfg['vector']!r}")
    _int(cfg, "checkpoint_every", 1)
    env = cfg["env"]
    if env["context_set"] not in ("train", "heldout", "extrapolate"):
        raise ConfigError(f"config: env.context_set must be train, heldout or extrapolate, got {env['context_set']!r}")
    if env["scenarios"] is not None and (
        not isinstance(env["scenarios"], list) or not all(isinstance(s, str) for s in env["scenarios"])
    ):
        raise ConfigError(f"config: env.scenarios must be a list of scenario names, got {env['scenarios']!r}")
    if env["weights"] is not None:
        if not isinstance(env["weights"], Mapping):
            raise ConfigError(f"config: env.weights must be a mapping, got {env['weights']!r}")
        known = ("vibration", "responsiveness", "contact_loss", "violation")
        for k in env["weights"]:
            if k not in known:
                raise ConfigError(f"config: unknown key 'env.weights.{k}' (known: {list(known)})")
            _num(env["weights"], k, "env.weights.")
    if env["calibration"] is not None:
        if not isinstance(env["calibration"], str):
            raise ConfigError(f"config: env.calibration must be a path, got {env['calibration']!r}")
        from admitgym.sim.calibration import calibration_overrides

        calibration_overrides(env["calibration"])  # a bad file is reported before anything runs
    if env["action_space"] is not None and env["action_space"] not in ("box", "wide"):
        raise ConfigError(f"config: env.action_space must be 'box' or 'wide', got {env['action_space']!r}")
    if env["per_joint"] is not None and not isinstance(env["per_joint"], bool):
        raise ConfigError(f"config: env.per_joint must be true or false, got {env['per_joint']!r}")
    if env["episode_overrides"] is not None and not isinstance(env["episode_overrides"], Mapping):
        raise ConfigError("config: env.episode_overrides must map scenario names to override mappings")
    p = cfg["ppo"]
    for k in ("n_steps", "batch_size", "n_epochs"):
        _int(p, k, 1, "ppo.")
    for k in ("learning_rate", "clip_range"):
        _num(p, k, "ppo.", positive=True)
    for k in ("ent_coef", "gamma", "gae_lambda"):
        _num(p, k, "ppo.")
    s = cfg["sac"]
    for k in ("batch_size", "buffer_size", "train_freq", "gradient_steps"):
        _int(s, k, 1, "sac.")
    _int(s, "learning_starts", 0, "sac.")
    for k in ("learning_rate", "tau"):
        _num(s, k, "sac.", positive=True)
    _num(s, "gamma", "sac.")
    r = cfg["random"]
    _int(r, "repeats", 1, "random.")
    _num(r, "radius", "random.", positive=True)
    if not (
        r["center"] is None or r["center"] == "table1" or (isinstance(r["center"], list) and len(r["center"]) == 4)
    ):
        raise ConfigError(f"config: random.center must be null, 'table1' or 4 numbers, got {r['center']!r}")
    if not isinstance(r["common"], bool):
        raise ConfigError(f"config: random.common must be true or false, got {r['common']!r}")
    c = cfg["cmaes"]
    _num(c, "sigma0", "cmaes.", positive=True)
    _num(c, "maxstd", "cmaes.", positive=True)
    _int(c, "popsize", 2, "cmaes.")
    _int(c, "repeats", 1, "cmaes.")
    _int(c, "restarts", 0, "cmaes.")
    n_x = 4 * (6 if env["per_joint"] else 1)
    if not (c["x0"] in ("table1", "center") or (isinstance(c["x0"], list) and len(c["x0"]) == n_x)):
        raise ConfigError(f"config: cmaes.x0 must be 'table1', 'center' or a list of {n_x} numbers, got {c['x0']!r}")
    _int(cfg["selection"], "top", 1, "selection.")
    _int(cfg["selection"], "contexts", 1, "selection.")
    o = cfg["optuna"]
    if o["sampler"] not in ("nsga2", "tpe"):
        raise ConfigError(f"config: optuna.sampler must be 'nsga2' or 'tpe', got {o['sampler']!r}")
    _int(o, "population", 2, "optuna.")
    _int(o, "contexts", 1, "optuna.")
    _int(o, "batch", 1, "optuna.")
    if o["schedule"] not in SCHEDULES:
        raise ConfigError(f"config: optuna.schedule must be one of {list(SCHEDULES)}, got {o['schedule']!r}")
    for k in ("storage", "study_name"):
        if o[k] is not None and not isinstance(o[k], str):
            raise ConfigError(f"config: optuna.{k} must be a string or null, got {o[k]!r}")
    return cfg


def load_config(path: str | Path | Mapping[str, Any] | None, calibration: str | Path | None = None) -> dict[str, Any]:
    """Read and validate a training config (a YAML path, a name in configs/train, or a mapping).

    ``calibration`` (a file of ``admitgym identify``) replaces the config's ``env.calibration``.
    """
    if calibration is not None:
        cfg = load_config(path)
        cfg["env"]["calibration"] = str(calibration)
        return validate_config(cfg)
    if path is None or isinstance(path, Mapping):
        return validate_config(path)
    p = resolve_config(path, "train")  # a path, a bare name (quick, full), or configs/train/... from anywhere
    data = read_yaml(p, "training config")
    try:
        return validate_config(data)
    except ConfigError as exc:
        raise ConfigError(f"{p}: {exc}") from None


# -- environment ----------------------------------------------------------------------------------------
def env_kwargs(cfg: Mapping[str, Any]) -> dict[str, Any]:
    """Constructor arguments of LimiterTuningEnv from a config's ``env`` section (None entries left out)."""
    return {k: v for k, v in cfg["env"].items() if v is not None}


def make_env(cfg: Mapping[str, Any]):
    """A LimiterTuningEnv for the config (not seeded: call reset(seed=...))."""
    from admitgym.envs.limiter_tuning import LimiterTuningEnv

    return LimiterTuningEnv(**env_kwargs(cfg))


def env_twins(cfg: Mapping[str, Any]) -> int:
    """How many twins the config's environment draws its episodes' unknowns from."""
    env = make_env(cfg)
    n = env.n_twins
    env.close()
    return n


def context_sampler(cfg: Mapping[str, Any]):
    """The ContextSet the config's environment draws from (for tuners that pin contexts themselves)."""
    from admitgym.envs.context import apply_calibration, context_set, load_env_config

    env = cfg["env"]
    data = load_env_config(env["config"])
    if env["scenarios"] is not None:
        data = {**data, "scenarios": list(env["scenarios"])}
    return apply_calibration(context_set(data, env["context_set"]), env.get("calibration"))


def seed_everything(seed: int) -> None:
    random.seed(seed)
    np.random.seed(seed % 2**32)  # noqa: NPY002  (libraries that still draw from the global state)
    try:
        import torch

        torch.manual_seed(seed)
    except ImportError:  # pragma: no cover
        pass


# -- history ------------------------------------------------------------------------------------------
def history_row(episode: int, info: Mapping[str, Any]) -> dict[str, Any]:
    """The history row of one episode from the environment's step info."""
    ctx, par, met = info["context"], info["params"], info["metrics"]
    row = {
        "episode": int(episode),
        "reward": float(info["reward"]),
        "vibration_ratio": float(info["vibration_ratio"]),
        "responsiveness_ratio": float(info["responsiveness_ratio"]),
        "contact_losses": int(met["contact_losses"]),
        "violations": int(met["violations"]),
    }
    for k in ("J", "Js", "Jy", "H"):
        v = par[k]
        row[k] = float(v if np.isscalar(v) else np.asarray(v, dtype=float)[0])
    for k in ("scenario", "dead_time", "bandwidth_hz", "stiffness_class", "pole_stiffness", "payload"):
        row[k] = ctx[k]
    return row


class HistoryWriter:
    """Appends rows to ``history.csv``, flushing each so an interrupted run keeps its episodes."""

    def __init__(self, path: Path, append: bool = False) -> None:
        self.path = Path(path)
        exists = append and self.path.exists() and self.path.stat().st_size > 0
        self._fh = self.path.open("a" if exists else "w", newline="")
        self._w = csv.DictWriter(self._fh, fieldnames=HISTORY_COLUMNS)
        if not exists:
            self._w.writeheader()
        self.count = 0

    def write(self, row: Mapping[str, Any]) -> None:
        self._w.writerow({k: row[k] for k in HISTORY_COLUMNS})
        self._fh.flush()
        self.count += 1

    def close(self) -> None:
        self._fh.close()


def read_history(path: Path) -> list[dict[str, Any]]:
    """The rows of a history.csv, numbers converted."""
    rows = []
    with Path(path).open(newline="") as fh:
        for r in csv.DictReader(fh):
            out: dict[str, Any] = {}
            for k, v in r.items():
                if k in ("scenario", "stiffness_class"):
                    out[k] = v
                elif k in ("episode", "contact_losses", "violations"):
                    out[k] = int(v)
                else:
                    out[k] = float(v)
            rows.append(out)
    return rows


def truncate_history(path: Path, last_episode: int) -> int:
    """Keep only the rows with episode <= last_episode (for a resume); return how many remain."""
    path = Path(path)
    if not path.exists():
        return 0
    with path.open(newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if int(r["episode"]) <= last_episode]
    buf = io.StringIO(newline="")
    w = csv.DictWriter(buf, fieldnames=HISTORY_COLUMNS)
    w.writeheader()
    w.writerows(rows)
    write_atomic(path, buf.getvalue())
    return len(rows)


# -- run files ----------------------------------------------------------------------------------------
def now_iso() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


class RunRecord:
    """Writes ``run.json`` at the start (finished = null) and again at the end with the wall time."""

    def __init__(self, out: Path, method: str, cfg: Mapping[str, Any], seed: int, episodes: int) -> None:
        self.out = Path(out)
        self.t0 = time.perf_counter()
        prev = {}
        if (self.out / "run.json").exists():
            try:
                prev = json.loads((self.out / "run.json").read_text())
            except (OSError, json.JSONDecodeError):
                prev = {}
        self.data = {
            "method": method,
            "config": dict(cfg),
            "config_hash": config_hash(cfg),
            "seed": int(seed),
            "episodes": int(episodes),
            "code_version": _code_version(),
            "started": now_iso(),
            "finished": None,
            "wall_s": None,
        }
        if cfg.get("env", {}).get("calibration"):
            from admitgym.sim.calibration import calibration_record

            # which file (and which bytes of it) the twin was calibrated with: export checks it is unchanged
            self.data["calibration"] = calibration_record(cfg["env"]["calibration"])
        self.prev_wall = float(prev.get("wall_s") or 0.0) if prev.get("method") == method else 0.0
        write_json(self.out / "run.json", self.data)

    def finish(self, resumed: bool = False) -> dict[str, Any]:
        self.data["finished"] = now_iso()
        self.data["wall_s"] = round(time.perf_counter() - self.t0 + (self.prev_wall if resumed else 0.0), 3)
        write_json(self.out / "run.json", self.data)
        return self.data


def _code_version() -> str:
    from admitgym._version import code_version

    return code_version()


def space_of(cfg: Mapping[str, Any]) -> str:
    """The action space a config's environment uses: ``env.action_space`` (None: the environment's ``box``)."""
    return cfg["env"].get("action_space") or "box"


def write_best(
    out: Path, method: str, action: Iterable[float], reward: float, base=None, space: str = "box", **extra: Any
) -> dict:
    """Write ``best.json`` for an action of the ``space`` map (Table 1's M, B, K, V, A, T stay fixed; the box
    keeps P too; 4 n numbers: one set per joint); return its content."""
    from admitgym.control.params import LimiterParams
    from admitgym.envs.space import action_map

    a = np.clip(np.asarray(list(action), dtype=float), -1.0, 1.0)
    params = action_map(space).to_params(a, base or LimiterParams.paper(), max(1, a.size // 4))
    best = {
        "params": params.to_dict(),
        "action": [float(x) for x in a],
        "action_space": space,
        "reward": float(reward),
        "method": method,
    }
    best.update(extra)
    write_json(Path(out) / "best.json", best)
    return best


def table1_action(space: str = "box") -> np.ndarray:
    """The action of the paper's Table 1 parameters: exact and interior in ``wide``; in ``box`` J sits just
    inside the lower edge (clipped to the box)."""
    from admitgym.control.params import LimiterParams
    from admitgym.envs.space import action_map

    return np.clip(action_map(space).to_action(LimiterParams.paper()), -1.0, 1.0)


class EpisodeRunner:
    """Runs episodes for the black-box tuners, ``n_envs`` at a time, and records each in the history.

    Budget: ``simulated`` counts every scenario rollout, the tuner's episodes and the Table 1 references the
    environments' caches had to run (their ``simulated_episodes`` counters); ``left`` is ``budget`` minus
    that, and a batch runs only as many episodes as fit even if each needs its reference (2 rollouts; a
    vector step runs every environment, padding included, and the padding is counted), so ``simulated``
    never exceeds ``budget``.

    ``vector: native`` (the config's key): one :class:`~admitgym.envs.vector.LimiterTuningVectorEnv` of
    ``n_envs`` sub-environments in this process, each step's episodes in lockstep on the batched twin (one
    Table 1 cache for all); its reset is seeded with ``seed`` (sub-environment i with ``seed + i``) and every
    step auto-resets, pinned contexts are a per-sub-environment reset. ``vector: subproc``: with ``n_envs``
    1 the environment runs in this process: its first reset is seeded with ``seed`` and later ones continue
    its generator (pinned contexts do not consume draws); with more, a ``SubprocVecEnv`` like the RL runs'
    (environment i seeded with ``seed + i``, auto-reset after each one-step episode). Either way a seed fixes
    the sequence of contexts, and it is the same sequence PPO/SAC see with the same ``n_envs``, and the same
    episodes give the same metrics. A batch smaller than ``n_envs`` (only at an odd end of the budget) pads
    the step with copies whose episodes are discarded (on the last pinned context, if pinned).
    """

    def __init__(self, cfg: Mapping[str, Any], out: Path, seed: int, budget: int, progress: bool = True) -> None:
        self.n_envs = int(cfg.get("n_envs", 1))
        self.seed = int(seed)
        self.budget = int(budget)
        self.episode = 0
        self.simulated = 0
        self.env = self.venv = self.native = None
        if cfg.get("vector", DEFAULTS["vector"]) == "native":
            from admitgym.envs.vector import LimiterTuningVectorEnv

            self.native = LimiterTuningVectorEnv(num_envs=self.n_envs, **env_kwargs(cfg))
            self.native.reset(seed=self.seed)
        elif self.n_envs > 1:
            import functools

            from stable_baselines3.common.vec_env import SubprocVecEnv

            self.venv = SubprocVecEnv([functools.partial(make_env, dict(cfg)) for _ in range(self.n_envs)])
            self.venv.seed(self.seed)
            self.venv.reset()
        else:
            self.env = make_env(cfg)
            self.env.reset(seed=self.seed)  # draws the first context, as a vector env's first reset does
        self._fresh = True
        self._counted = 0  # the environments' simulated_episodes, summed, at the last count
        self.history = HistoryWriter(Path(out) / "history.csv")
        self._bar = None
        if progress:
            from tqdm import tqdm

            self._bar = tqdm(total=self.budget, unit="ep", dynamic_ncols=True)

    @property
    def left(self) -> int:
        """Simulated episodes left in the budget."""
        return self.budget - self.simulated

    @property
    def references(self) -> int:
        """Rollouts run so far besides the recorded episodes (counted in ``simulated``): Table 1's references,
        and the discarded padding of a vector step at an odd end of a batch."""
        return self.simulated - self.episode

    def run(self, action: np.ndarray) -> tuple[float, dict[str, Any]]:
        """One episode with ``action`` on the next context; returns its reward and info."""
        return self.run_many([action])[0]

    def run_many(self, actions: list[np.ndarray], contexts: list | None = None) -> list[tuple[float, dict[str, Any]]]:
        """One episode per action while the budget lasts, ``n_envs`` in parallel; (reward, info) each, in order.

        ``contexts`` (a Context per action) pins each episode's context instead of drawing the next one.
        """
        actions = [np.asarray(a, dtype=np.float32) for a in actions]
        results: list[tuple[float, dict[str, Any]]] = []
        single = self.env is not None
        for k in range(0, len(actions), self.n_envs):
            # each episode may need its Table 1 reference too; a vector step runs all n_envs environments
            fit = self.left // 2 if single else (self.n_envs if self.left >= 2 * self.n_envs else 0)
            if fit < 1:
                break
            chunk = actions[k : k + min(self.n_envs, fit)]
            ctxs = None if contexts is None else contexts[k : k + len(chunk)]
            if single:
                if ctxs is not None:
                    self.env.reset(options={"context": ctxs[0]})
                elif not self._fresh:
                    self.env.reset()
                infos = [self.env.step(chunk[0])[4]]
                self._fresh = False
            elif self.native is not None:
                infos = _native_step(self.native, chunk, ctxs)
            else:
                if ctxs is not None:
                    for i, ctx in enumerate(ctxs):
                        self.venv.env_method("reset", options={"context": ctx}, indices=[i])
                batch = np.stack(chunk + [chunk[-1]] * (self.n_envs - len(chunk)))
                _, _, _, all_infos = self.venv.step(batch)
                infos = list(all_infos[: len(chunk)])
            now = self._env_count()
            step_sims, self._counted = now - self._counted, now
            self.simulated += step_sims
            for info in infos:
                self.episode += 1
                self.history.write(history_row(self.episode, info))
                results.append((float(info["reward"]), info))
                if self._bar is not None:
                    self._bar.update(1)
                    self._bar.set_postfix(reward=f"{info['reward']:.3f}")
        return results

    def _env_count(self) -> int:
        if self.env is not None:
            return int(self.env.simulated_episodes)
        if self.native is not None:
            return int(self.native.simulated_episodes)
        return int(sum(self.venv.get_attr("simulated_episodes")))

    def close(self) -> None:
        self.history.close()
        if self._bar is not None:
            self._bar.close()
        for env in (self.env, self.venv, self.native):
            if env is not None:
                env.close()


def _native_step(venv, chunk: list[np.ndarray], contexts: list | None) -> list[dict[str, Any]]:
    """The infos of one step of the native vector environment with ``chunk``'s actions (padded to its
    ``num_envs`` with copies of the last), its sub-environments first pinned to ``contexts`` if given (the
    padding to the last of them)."""
    from admitgym.envs.vector import unbatch_info

    pad = venv.num_envs - len(chunk)
    if contexts is not None:
        venv.reset(options=[{"context": c} for c in [*contexts, *[contexts[-1]] * pad]])
    _, _, _, _, infos = venv.step(np.stack([*chunk, *[chunk[-1]] * pad]))
    return [unbatch_info(infos["final_info"], i) for i in range(len(chunk))]
