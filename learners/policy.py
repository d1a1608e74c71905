"""Trained RL models as team policies: :class:`RLTeam` (``rl:path/to/model.zip``), the model files' metadata and
its checks, and the self-play snapshot pool's team.

A model file is a Stable-Baselines3 ``.zip`` with one more member, ``sslenv_meta.json``: the field, team size,
observation layout size and action layout it was trained for (:func:`save_model`). :func:`load_model` checks
them against the match it is used in and says what differs.

``register_rl_teams()`` makes ``rl:PATH`` a team name everywhere (``ssl-soccer match --blue rl:runs/x/model.zip``):
through ``sslenv.policies.base.register_team_prefix`` where sslenv has it, else by registering the given paths
one by one. Nothing here imports torch or Stable-Baselines3 until a model is loaded.
"""

from __future__ import annotations

import json
import zipfile
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from sslenv.policies.base import TeamContext

__all__ = [
    "META_NAME",
    "META_FORMAT",
    "ModelMeta",
    "RLTeam",
    "PoolTeam",
    "load_model",
    "model_meta",
    "read_meta",
    "register_rl_teams",
    "rl_factory",
    "save_model",
]

META_NAME = "sslenv_meta.json"
META_FORMAT = "ssl-soccer-rl/1"
RL_PREFIX = "rl:"

ModelMeta = dict[str, Any]


def model_meta(context: TeamContext, **extra: Any) -> ModelMeta:
    """The metadata of a model acting for a team of ``context`` (its field, size and layouts)."""
    per_robot = int(context.layout.size)
    return {
        "format": META_FORMAT,
        "field": context.field.name,
        "n_robots": context.n_robots,
        "obs_size_per_robot": per_robot,
        "obs_size": per_robot * context.n_robots,
        "action_mode": context.action_mode,
        "action_size": (5 if context.action_mode == "velocity" else 6) * context.n_robots,
        **extra,
    }


def save_model(model: Any, path: str | Path, meta: Mapping[str, Any]) -> Path:
    """Save an SB3 model to ``path`` (``.zip`` added if missing) with ``meta`` inside the zip."""
    path = Path(path)
    if path.suffix != ".zip":
        path = path.with_suffix(path.suffix + ".zip") if path.suffix else path.with_suffix(".zip")
    path.parent.mkdir(parents=True, exist_ok=True)
    model.save(path)
    with zipfile.ZipFile(path, "a") as z:
        z.writestr(META_NAME, json.dumps(dict(meta), indent=2, default=str))
    return path


def read_meta(path: str | Path) -> ModelMeta:
    """The metadata stored in a model file.

    Raises:
        FileNotFoundError: when there is no file at ``path``.
        ValueError: when it is not a model written by :func:`save_model`.
    """
    path = Path(path)
    if not path.is_file():
        hint = f" (did you mean {path.with_suffix('.zip')}?)" if path.with_suffix(".zip").is_file() else ""
        raise FileNotFoundError(
            f"RL model {str(path)!r} not found{hint}; expected a .zip written by learners.train (runs/NAME/model.zip)"
        )
    try:
        with zipfile.ZipFile(path) as z:
            if META_NAME not in z.namelist():
                raise ValueError(
                    f"{path}: a zip without {META_NAME}; expected a model saved by learners.policy.save_model"
                )
            meta = json.loads(z.read(META_NAME))
    except zipfile.BadZipFile:
        raise ValueError(f"{path}: not a model file (not a zip); expected a .zip written by learners.train") from None
    if meta.get("format") != META_FORMAT:
        raise ValueError(f"{path}: model format {meta.get('format')!r}; expected {META_FORMAT!r}")
    return meta


def check_meta(meta: Mapping[str, Any], context: TeamContext, path: str | Path) -> None:
    """Raise ``ValueError`` naming every difference between a model's metadata and the team it should play."""
    want = model_meta(context)
    wrong = [k for k in ("field", "n_robots", "obs_size_per_robot", "action_mode") if meta.get(k) != want[k]]
    if wrong:
        have = ", ".join(f"{k}={meta.get(k)!r}" for k in wrong)
        need = ", ".join(f"{k}={want[k]!r}" for k in wrong)
        raise ValueError(
            f"RL model {str(path)!r} was trained for {have}, but this match needs {need} "
            f"(field {context.field.name!r}, {context.n_robots} robots per team, "
            f"{want['obs_size_per_robot']} observation values per robot); train a model for this setup"
        )


_CACHE: dict[tuple[str, float], tuple[Any, ModelMeta]] = {}
_THREADS = {"set": False}


def load_model(path: str | Path, context: TeamContext | None = None) -> tuple[Any, ModelMeta]:
    """The SB3 model (CPU) and metadata in ``path``; checked against ``context`` when given. Cached per file
    version in this process. The first load sets torch to one intra-op thread (single observations: on a busy
    2-core machine two threads made inference several times slower).

    Raises:
        FileNotFoundError: for a missing file.
        ValueError: for a file that is not a model, or one trained for another field, team size or layout.
    """
    path = Path(path)
    meta = read_meta(path)
    if context is not None:
        check_meta(meta, context, path)
    key = (str(path.resolve()), path.stat().st_mtime)
    if key not in _CACHE:
        import torch
        from stable_baselines3 import PPO

        if not _THREADS["set"]:  # one-sample inference: one thread is much faster on a busy machine
            torch.set_num_threads(1)
            _THREADS["set"] = True

        algo = {"PPO": PPO}.get(meta.get("algo", "PPO"))
        if algo is None:
            raise ValueError(f"{path}: unsupported algorithm {meta.get('algo')!r}; expected 'PPO'")
        model = algo.load(path, device="cpu")
        _CACHE[key] = (model, meta)
    return _CACHE[key]


class RLTeam:
    """A trained model as a team policy (observation ``"vector"``), playing as it was trained (its metadata's
    ``control`` and ``action_repeat``): ``control="team"`` — one forward pass on the team's observations for
    every robot's action; ``"attacker"`` — the robot nearest the ball (re-chosen at every decision, the current
    one kept unless another is 0.15 m nearer: :func:`learners.scenarios.pick_attacker`) acts from its own
    vector, the others stand still. With ``action_repeat=k`` the policy decides at every k-th call (from the
    first after :meth:`reset`) and repeats its actions in between.

    With ``support`` (a registered team name acting from vector observations, e.g. ``"scripted"``) a model
    trained with ``control="attacker"`` plays one role inside that team: the support team commands every robot
    at every call and the learned attacker's action replaces the command of the robot nearest the ball; robot 0
    (the support team's goalie) is never the attacker. Team name ``rl+scripted:PATH``; a model trained with a
    support team (its metadata's ``support``) plays inside it as ``rl:PATH`` too.

    Args:
        context: The team's context (field, team size and layout must match the model's).
        path: The model file.
        deterministic: Act with the policy's mean action (default) or sample.
        support: The team the attacker plays in (None: the others stand still).

    Raises:
        ValueError: a ``support`` team for a model trained with ``control="team"``, or one that does not act
            from vector observations.
    """

    observation = "vector"

    def __init__(
        self, context: TeamContext, path: str | Path, deterministic: bool = True, support: str | None = None
    ) -> None:
        self.context = context
        self.path = Path(path)
        self.model, self.meta = load_model(self.path, context)
        self.deterministic = deterministic
        self._act = 5 if context.action_mode == "velocity" else 6
        self._size = int(context.layout.size)
        self._zero_obs = np.zeros(self._size, dtype=np.float32)
        self._zero_act = np.zeros(self._act, dtype=np.float32)
        self.control = str(self.meta.get("control", "team"))
        self.action_repeat = int(self.meta.get("action_repeat", 1))
        self.features = str(self.meta.get("features", "raw"))
        known = self.control in ("team", "attacker") and self.features in ("raw", "egocentric")
        if not known or self.action_repeat < 1:
            raise ValueError(f"RL model {str(self.path)!r}: control={self.control!r}, action_repeat="
                             f"{self.action_repeat!r}, features={self.features!r}; expected 'team' or 'attacker', "
                             "a positive int and 'raw' or 'egocentric'")  # fmt: skip
        self._index = {a: i for i, a in enumerate(context.agents)}
        self._scale = (float(context.layout.x_scale), float(context.layout.y_scale))
        self.attacker = -1
        self._calls = 0
        self._held: dict[str, np.ndarray] = {}
        if support is None:
            support = self.meta.get("support")  # trained inside a team: it plays inside that team
        self.support_name = support
        self.support: Any = None
        if support is not None:
            from learners.scenarios import check_support
            from sslenv.policies import make_team

            check_support(support, self.control, f"RL model {str(self.path)!r}")
            self.support = make_team(support, context)

    def reset(self, seed: int | None = None) -> None:
        """Forget the held action and the attacker; seeds a stochastic policy."""
        self._calls = 0
        self._held = {}
        self.attacker = -1
        if self.support is not None:
            self.support.reset(seed)
        if seed is not None and not self.deterministic:
            import torch

            torch.manual_seed(seed)

    def act(self, observations: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Every ``action_repeat``-th call a decision (module docstring), else the held actions."""
        if not observations:
            return {}
        decide = self._calls % self.action_repeat == 0 or not self._held
        self._calls += 1
        if decide:
            self._held = self._decide(observations)
        if self.support is not None:
            out = {a: np.asarray(v, dtype=np.float32) for a, v in self.support.act(observations).items()}
            me = self.context.agents[self.attacker] if self.attacker >= 0 else None
            if me in observations and me in self._held:
                out[me] = self._held[me]
            return {a: out.get(a, self._zero_act) for a in observations}
        return {a: self._held.get(a, self._zero_act) for a in observations}

    def _features(self, flat: np.ndarray, n: int) -> np.ndarray:
        if self.features == "raw":
            return flat
        from learners.features import augment

        return augment(flat, n, self._scale[0], self._scale[1], self.context.field.half_length)

    def _decide(self, observations: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        if self.control == "attacker":
            from learners.scenarios import pick_attacker

            sx, sy = self._scale
            present = {self._index[a]: np.asarray(o, dtype=np.float32) for a, o in observations.items()}
            positions = [(float(present[i][0]) * sx, float(present[i][1]) * sy) if i in present else (1e9, 1e9)
                         for i in range(len(self.context.agents))]  # fmt: skip
            any_obs = next(iter(present.values()))
            ball = (float(any_obs[10]) * sx, float(any_obs[11]) * sy)  # after the ego block (10 values)
            eligible = sorted(present)
            if self.support is not None and len(eligible) > 1:  # robot 0 is the support team's goalie
                eligible = [i for i in eligible if i != 0]
            self.attacker = pick_attacker(positions, ball, self.attacker, eligible)
            action, _ = self.model.policy.predict(self._features(present[self.attacker], 1),
                                                  deterministic=self.deterministic)  # fmt: skip
            action = np.clip(np.asarray(action, dtype=np.float32).reshape(-1), -1.0, 1.0)
            me = self.context.agents[self.attacker]
            return {a: (action if a == me else self._zero_act) for a in observations}
        flat = np.concatenate([np.asarray(observations.get(a, self._zero_obs), dtype=np.float32)
                               for a in self.context.agents])  # fmt: skip
        flat = self._features(flat, len(self.context.agents))
        action, _ = self.model.policy.predict(flat, deterministic=self.deterministic)
        action = np.clip(np.asarray(action, dtype=np.float32).reshape(-1), -1.0, 1.0)
        return {a: action[self._index[a] * self._act : (self._index[a] + 1) * self._act] for a in observations}


class PoolTeam:
    """Self-play opponent: at every reset, one snapshot of the pool directory (``*.zip``) plays.

    The newest snapshot is taken with probability ``latest_prob``, otherwise one uniformly from the pool. An
    empty pool plays as the idle team.

    Args:
        context: The team's context.
        pool_dir: Directory of snapshot models.
        seed: Seed of the choice.
        latest_prob: Probability of the newest snapshot.
    """

    observation = "vector"

    def __init__(self, context: TeamContext, pool_dir: str | Path, seed: int = 0, latest_prob: float = 0.5) -> None:
        self.context = context
        self.pool_dir = Path(pool_dir)
        self.latest_prob = float(latest_prob)
        self.rng = np.random.default_rng(seed)
        self.current: RLTeam | None = None
        self.current_path: Path | None = None

    def snapshots(self) -> list[Path]:
        """The pool's snapshots, oldest first (by name: ``snapshot_<steps>.zip``)."""
        return sorted(self.pool_dir.glob("*.zip"), key=lambda p: (len(p.stem), p.stem))

    def reset(self, seed: int | None = None) -> None:
        """Pick this episode's snapshot."""
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        pool = self.snapshots()
        if not pool:
            self.current = None
            return
        pick = pool[-1] if self.rng.random() < self.latest_prob else pool[int(self.rng.integers(len(pool)))]
        if pick != self.current_path:
            try:
                self.current = RLTeam(self.context, pick)
                self.current_path = pick
            except (OSError, ValueError, zipfile.BadZipFile):  # a snapshot being written right now
                pass

    def act(self, observations: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """The chosen snapshot's actions (zeros with an empty pool)."""
        if self.current is None:
            return {a: np.zeros(5, dtype=np.float32) for a in observations}
        return self.current.act(observations)


class _RLFactory:
    """Builds :class:`RLTeam` for one model file (inside a ``support`` team, if given); has ``observation =
    "vector"`` for match runners."""

    observation = "vector"

    def __init__(self, path: str, support: str | None = None) -> None:
        self.path = path
        self.support = support

    def __call__(self, context: TeamContext) -> RLTeam:
        return RLTeam(context, self.path, support=self.support)

    def __repr__(self) -> str:
        return f"rl:{self.path}" if self.support is None else f"rl+{self.support}:{self.path}"


def rl_factory(path: str | Path) -> _RLFactory:
    """The team factory of ``rl:PATH`` (checks that the file exists and is a model now, the fit on use).

    Raises:
        FileNotFoundError, ValueError: as :func:`read_meta`.
    """
    text = str(path)
    if text.startswith(RL_PREFIX):
        text = text[len(RL_PREFIX) :]
    if not text:
        raise ValueError("team 'rl:' needs a model path: rl:path/to/model.zip")
    read_meta(text)
    return _RLFactory(text)


def rl_scripted_factory(path: str | Path) -> _RLFactory:
    """The team factory of ``rl+scripted:PATH``: an attacker model (``--control attacker``) playing the
    attacker's role in the ``scripted`` team (goalie, circle defenders and supports scripted).

    Raises:
        FileNotFoundError, ValueError: as :func:`read_meta`; ValueError for a model that drives a whole team.
    """
    text = str(path)
    if text.startswith("rl+scripted:"):
        text = text[len("rl+scripted:") :]
    if not text:
        raise ValueError("team 'rl+scripted:' needs a model path: rl+scripted:path/to/model.zip")
    from learners.scenarios import check_support

    check_support("scripted", read_meta(text).get("control", "team"), f"team 'rl+scripted:{text}'")
    return _RLFactory(text, support="scripted")


class _TunedFactory:
    """Builds the playbook with learned tactic parameters (``tuned:params.json``, kind b)."""

    observation = "frames"

    def __init__(self, path: str) -> None:
        from learners.tuning import load_params

        self.path = path
        self.params = load_params(path)

    def __call__(self, context: TeamContext) -> Any:
        from learners.tuning import TunedPlaybookTeam

        return TunedPlaybookTeam(context, params=self.params)

    def __repr__(self) -> str:
        return f"tuned:{self.path}"


class _BanditFactory:
    """Builds the playbook with a learned play selector (``bandit:selector.json``, kind c)."""

    observation = "frames"

    def __init__(self, path: str) -> None:
        if not Path(path).is_file():
            raise FileNotFoundError(f"selector state {path!r} not found; expected a selector.json from kind 'c'")
        self.path = path

    def __call__(self, context: TeamContext) -> Any:
        from learners.selection import bandit_team

        return bandit_team(context, state=self.path)

    def __repr__(self) -> str:
        return f"bandit:{self.path}"


PREFIXES: dict[str, Any] = {
    "rl": rl_factory,
    "rl+scripted": rl_scripted_factory,
    "tuned": _TunedFactory,
    "bandit": _BanditFactory,
}
"""Team-name prefixes of learned teams: ``rl:model.zip`` (kind a), ``tuned:params.json`` (b),
``bandit:selector.json`` (c)."""


def register_rl_teams(paths: Iterable[str | Path] = ()) -> None:
    """Make the learned teams names: ``rl:PATH``, ``tuned:PATH`` and ``bandit:PATH`` for every path through
    sslenv's prefix hook when it has one (``sslenv.policies.base.register_team_prefix(prefix, resolver)``), and
    each of ``paths`` (given with their prefix; a bare path is an ``rl:`` model) by name in any case."""
    from sslenv.policies import base

    hook = getattr(base, "register_team_prefix", None)
    if hook is not None:
        for prefix, resolver in PREFIXES.items():
            hook(prefix, resolver)
    for p in paths:
        text = str(p)
        prefix, sep, rest = text.partition(":")
        if not sep or prefix not in PREFIXES:
            prefix, rest = "rl", text
        base.register_team(f"{prefix}:{rest}", PREFIXES[prefix](rest))
