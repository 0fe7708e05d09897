"""Wingman from Python: the UAV avoidance environment, the planner, checkpoints and evaluations.

    import wingman
    env = wingman.Env(seed=1, config={"env.observation": "local"})
    obs, info = env.reset()
    obs, reward, terminated, truncated, info = env.step(2)

`config` takes the keys of `wingman ... --set KEY=VALUE` (see `wingman train --print-config`);
values may be Python strings, numbers, booleans or lists. docs/python.md describes every call.
"""

import json as _json
import os as _os

import numpy as _np

from . import _core
from ._core import CheckpointError, ConfigError, MapError, OUTCOMES, PITCH_DEGREES

__all__ = [
    "Box", "Discrete", "Env", "EnvBatch", "Policy", "PlanningError", "ConfigError",
    "CheckpointError", "MapError", "OUTCOMES", "PITCH_DEGREES", "evaluate", "plan", "load_map",
    "scenarios", "stream_city", "tier_names",
]

NUM_ACTIONS = len(PITCH_DEGREES)

# Set names: the config's (env batches) and `wingman eval --scenarios`' (evaluations) both work.
_BATCH_SETS = {"held-out": "held_out", "unseen-maps": "held_out_maps"}
_EVAL_SETS = {"held_out": "held-out", "held_out_maps": "unseen-maps"}


def _sets(config):
    """{"env.observation": "local", "map.city.nx": 80} -> ["env.observation=local", ...]."""
    if config is None:
        return []
    if not isinstance(config, dict):
        raise TypeError(f"config: expected a dict of KEY: VALUE overrides, got {type(config).__name__}")
    out = []
    for key, value in config.items():
        if not isinstance(key, str) or not key:
            raise ConfigError(f"config key {key!r}: expected a dotted key such as 'env.observation'")
        text = value if isinstance(value, str) else _json.dumps(value)  # JSON is YAML
        out.append(f"{key}={text}")
    return out


class Box:
    """A continuous space: the fields of gymnasium.spaces.Box (to_gymnasium() builds one)."""

    def __init__(self, low, high, shape, dtype):
        self.low, self.high, self.shape, self.dtype = low, high, tuple(shape), _np.dtype(dtype)

    def to_gymnasium(self):
        from gymnasium import spaces
        return spaces.Box(low=self.low, high=self.high, shape=self.shape, dtype=self.dtype)

    def __repr__(self):
        return f"Box(low={self.low}, high={self.high}, shape={self.shape}, dtype={self.dtype})"


class Discrete:
    """A finite space {0, ..., n - 1}: the fields of gymnasium.spaces.Discrete."""

    def __init__(self, n, dtype="int64"):
        self.n, self.shape, self.dtype = n, (), _np.dtype(dtype)

    def to_gymnasium(self):
        from gymnasium import spaces
        return spaces.Discrete(self.n)

    def __repr__(self):
        return f"Discrete({self.n})"


def _spaces(obs_dim, num_envs=None):
    # Every observation value is scaled into [-1, 1] by the environment (worker/observation.h).
    shape = (obs_dim,) if num_envs is None else (num_envs, obs_dim)
    return Box(-1.0, 1.0, shape, "float32"), Discrete(NUM_ACTIONS)


class EnvBatch:
    """num_envs environments stepped at once (worker::EnvBatch), env e seeded from seed + e.

    step(actions) takes an integer array [num_envs] (each in 0..4, the pitch PITCH_DEGREES[a]) and
    returns (obs [E, obs_dim] float32, reward [E] float32, terminated [E] bool, truncated [E] bool,
    info) where info holds final_obs [E, obs_dim], outcome [E] uint8 (index into OUTCOMES, 0 while
    flying), episode_return [E] float32 and episode_length [E] int32 (valid where an episode ended).

    The arrays are read-only views of the batch's buffers, not copies: the next step() overwrites
    them (copy what must outlive it, e.g. obs.copy() for a replay buffer).

    Auto-reset as EnvPool and SB3's VecEnv: an environment whose episode ends is reset within the
    same step; obs then holds its new episode's first observation and info["final_obs"] the last
    observation of the episode that ended.

    set: "train" (the training scenarios with the training variation, or the scenario stream with
    scenarios.mode = stream, as `wingman train` flies them), or an evaluation set flown as the env
    section says: "validation", "held_out" ("held-out"), "held_out_maps" ("unseen-maps").
    order: "random" (each env draws scenarios with its own RNG) or "cycle" (env e flies scenarios
    e, e + E, ...: each scenario in turn).

    Spaces as Gymnasium's vector environments: single_observation_space [obs_dim] and
    single_action_space Discrete(5) for one environment, observation_space [E, obs_dim].
    """

    def __init__(self, num_envs=1024, seed=1, config=None, set="train", order="random",
                 config_file=""):
        self._batch = _core.EnvBatch(int(num_envs), int(seed), _sets(config), str(config_file),
                                     _BATCH_SETS.get(set, set), order)
        self.num_envs = self._batch.num_envs
        self.single_observation_space, self.single_action_space = _spaces(self._batch.obs_dim)
        self.observation_space, _ = _spaces(self._batch.obs_dim, self.num_envs)
        self.action_space = Discrete(NUM_ACTIONS)

    @property
    def obs_dim(self):
        return self._batch.obs_dim

    def reset(self, seed=None):
        """Resets every environment (a seed re-seeds them: env e from seed + e) -> (obs, info)."""
        return self._batch.reset(seed)

    def step(self, actions):
        return self._batch.step(actions)

    def counts(self):
        """Finished episodes per outcome since the batch was made, and env steps."""
        return self._batch.counts()

    def scenario(self, env):
        """The scenario env `env` flies now: index, name, map, place, start, goal."""
        return self._batch.scenario(env)


class Env:
    """One environment with the Gymnasium calling convention (without requiring Gymnasium).

    reset(seed=None) -> (obs, info); step(action) -> (obs, reward, terminated, truncated, info).
    When an episode ends, obs is its last observation and info holds outcome (a name of
    OUTCOMES), episode_return and episode_length; call reset() for the next episode.
    Arguments as EnvBatch (set, order, config).
    """

    metadata = {"render_modes": []}
    render_mode = None

    def __init__(self, seed=1, config=None, set="train", order="random", config_file=""):
        self._batch = EnvBatch(1, seed, config, set, order, config_file)
        self.observation_space = self._batch.single_observation_space
        self.action_space = self._batch.single_action_space
        self._action = _np.zeros(1, dtype=_np.int32)
        self._needs_reset = True

    def reset(self, seed=None, options=None):
        obs, _ = self._batch.reset(seed)
        self._needs_reset = False
        return obs[0].copy(), {"scenario": self._batch.scenario(0)}

    def step(self, action):
        if self._needs_reset:
            raise RuntimeError("Env.step: call reset() first (the episode has ended or not begun)")
        a = int(action)
        if not 0 <= a < NUM_ACTIONS:
            raise ValueError(f"action {action!r}: expected an integer in [0, {NUM_ACTIONS})")
        self._action[0] = a
        obs, reward, terminated, truncated, info = self._batch.step(self._action)
        done = bool(terminated[0] or truncated[0])
        if not done:
            return obs[0].copy(), float(reward[0]), False, False, {}
        self._needs_reset = True
        ended = {"outcome": OUTCOMES[int(info["outcome"][0])],
                 "episode_return": float(info["episode_return"][0]),
                 "episode_length": int(info["episode_length"][0])}
        return info["final_obs"][0].copy(), float(reward[0]), bool(terminated[0]), bool(truncated[0]), ended

    def close(self):
        pass


class Policy:
    """A checkpoint (.wnet) acting with Wingman's forward pass.

    act(obs) -> actions: greedy (argmax Q for Q networks, argmax pi for actor-critics); with
    sample=True an actor-critic samples from pi (rng: a numpy Generator or a seed).
    obs: float32 [B, obs_dim] or [obs_dim] (then one action is returned).
    """

    def __init__(self, core):
        self._core = core
        self.kind = core.kind  # "q" | "actor_critic"
        self.path = core.path
        self.architecture = core.architecture
        self.obs_dim = core.obs_dim
        self.num_actions = core.num_actions
        self.metadata = _json.loads(core.metadata_json) if core.metadata_json else {}

    @classmethod
    def load(cls, path):
        path = _os.fspath(path)
        if not _os.path.isfile(path):
            raise FileNotFoundError(f"checkpoint '{path}': no such file")
        return cls(_core.Policy(path))

    def act(self, obs, sample=False, rng=None):
        one = _np.ndim(obs) == 1
        if sample:
            if self.kind != "actor_critic":
                raise ValueError(f"{self.path}: sample=True needs an actor-critic; a Q network acts greedily")
            p = self.probabilities(obs)
            rng = rng if isinstance(rng, _np.random.Generator) else _np.random.default_rng(rng)
            u = rng.random((p.shape[0], 1))
            a = (p.cumsum(axis=1) < u).sum(axis=1).clip(0, self.num_actions - 1)
        else:
            a = self._core.greedy(obs)
        return int(a[0]) if one else a

    def q_values(self, obs):
        if self.kind != "q":
            raise ValueError(f"{self.path}: an actor-critic has no Q values (use logits/value)")
        return self._core.outputs(obs)

    def logits(self, obs):
        if self.kind != "actor_critic":
            raise ValueError(f"{self.path}: a Q network has no policy logits (use q_values)")
        return self._core.outputs(obs)

    def probabilities(self, obs):
        z = self.logits(obs)
        z = _np.exp(z - z.max(axis=1, keepdims=True))
        return z / z.sum(axis=1, keepdims=True)

    def value(self, obs):
        return self._core.values(obs)

    def parameters(self):
        """The flat parameter vector in checkpoint order (docs/checkpoint-format.md)."""
        return self._core.parameters()

    def __call__(self, obs):
        return self._core.greedy(obs)

    def __repr__(self):
        return f"Policy.load({self.path!r})  # {self.architecture}"


class PlanningError(RuntimeError):
    """FM² found no path; .status and .message say why (e.g. start-in-obstacle)."""

    def __init__(self, status, message):
        super().__init__(f"no path: {status}: {message}")
        self.status, self.message = status, message


def plan(map_spec, start, goal, smooth=True, config=None, full=False):
    """FM² and Ceres smoothing on a map, as `wingman plan`: the smoothed path, an (N, 3) array.

    map_spec: as `--map` (e.g. "city:seed=1", "boxes:FILE.yaml"); start, goal: (x, y, z) in
    cells. With full=True, a dict with path, raw_path, status, smoothing, length,
    collision_free. Raises PlanningError when there is no path.
    """
    r = _core.plan(map_spec, [float(v) for v in start], [float(v) for v in goal], _sets(config), smooth)
    if r["status"] != "success":
        raise PlanningError(r["status"], r["message"])
    return r if full else r["path"]


def load_map(map_spec, config=None):
    """A map from a CLI spec: {spec, shape (nx, ny, nz), cell_size, occupied [nx, ny, nz] uint8}."""
    return _core.load_map(map_spec, _sets(config))


def scenarios(set="train", seed=1, config=None):
    """The scenarios of one set of the scenario library (train, held-out, validation,
    unseen-maps, near-start, middle, near-goal): dicts with map, place, start, goal, path
    [N, 3] (the smoothed FM² path) and masters (each with its path, speed, start_offset)."""
    return _core.scenarios(_EVAL_SETS.get(set, set), _sets(config), int(seed))


def stream_city(index, stream=0, seed=1, config=None):
    """City `index` of scenario stream `stream` (scenarios.mode = stream): its scenarios."""
    return _core.stream_city(int(index), int(stream), _sets(config), int(seed))


def tier_names():
    return list(_core.tier_names())


def _run_config(checkpoint):
    # A checkpoint in a run folder (RUN/checkpoints/x.wnet) is flown with RUN/config.yaml.
    run = _os.path.join(_os.path.dirname(_os.path.dirname(_os.path.abspath(checkpoint))), "config.yaml")
    return run if _os.path.isfile(run) else ""


def evaluate(policy, set=None, tier=None, episodes=0, envs=0, config=None, config_file=None, maps=()):
    """Flies a policy greedily, as `wingman eval --json`, and returns the same dict.

    policy: a checkpoint path, a Policy, or a callable obs [E, obs_dim] float32 -> actions [E].
    set: validation | held-out | unseen-maps | near-start | middle | near-goal (default: the
    config's eval.set); tier: T1 .. T8 (one dict) or "all" (a list), instead of set.
    A checkpoint in a run folder is flown with the run's config.yaml unless config_file is given.
    """
    if set is not None and tier is not None:
        raise ValueError(f"evaluate: set={set!r} and tier={tier!r} name two evaluations: give one")
    if isinstance(policy, Policy):
        policy = policy.path
    elif isinstance(policy, (str, _os.PathLike)):
        policy = _os.fspath(policy)
        if not _os.path.isfile(policy):
            raise FileNotFoundError(f"checkpoint '{policy}': no such file")
    if config_file is None:
        config_file = _run_config(policy) if isinstance(policy, str) else ""
    sets = _sets(config)
    if tier is not None:
        out = _json.loads(_core.evaluate_tiers(policy, tier, int(episodes), int(envs), sets, config_file,
                                               list(maps)))
        return out if tier == "all" else out[0]
    return _json.loads(_core.evaluate_set(policy, _EVAL_SETS.get(set, set) if set else "", int(episodes),
                                          int(envs), sets, config_file))
