"""Training configuration: one :class:`TrainConfig` for the three kinds of learner (SPEC §16, issue 8).

======  =====================================================================  ===============================
kind    what is trained                                                        unit of ``steps``
======  =====================================================================  ===============================
``a``   a PPO team (Stable-Baselines3) in ``SingleTeamEnv``, with a curriculum  environment steps (control
        of scenarios and self-play snapshot pools                               periods, 1/60 s each)
``b``   tactic/play parameters of the playbook (CEM over a small vector)       evaluation games
``c``   play selection (a LinUCB contextual bandit over the applicable plays)  games (played one after another)
======  =====================================================================  ===============================

Example::

    >>> cfg = TrainConfig(kind="a", opponent="idle", steps=2048, curriculum=parse_curriculum("empty_goal:1"))
    >>> cfg.run_dir.name
    'a-idle-s0'
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, fields, replace
from dataclasses import field as dc_field
from pathlib import Path
from typing import Any

__all__ = [
    "KINDS",
    "CurriculumStage",
    "DEFAULT_CURRICULUM",
    "DEFAULT_SHAPING",
    "TrainConfig",
    "parse_curriculum",
]

KINDS = ("a", "b", "c")
_KIND_ALIASES = {"rl": "a", "ppo": "a", "params": "b", "tactics": "b", "selection": "c", "selector": "c"}

DEFAULT_SHAPING: dict[str, float] = {"ball_progress": 0.2, "ball_approach": 0.05}
"""Reward shaping of kind ``a`` (weights of the env's shaping terms: metres of ball progress toward their goal
and of our nearest robot's approach to the ball per step)."""


@dataclass(frozen=True)
class CurriculumStage:
    """One stage of the kind-``a`` curriculum.

    Attributes:
        scenario: A scenario name of :data:`learners.scenarios.SCENARIOS` (``empty_goal``, ``goalie``,
            ``small_sided``, ``full``).
        fraction: Share of the training steps spent in this stage (the stages' shares are normalised).
        max_seconds: Episode length (simulated s); None: the scenario's default.
        opponent: The opponent in this stage; None: the config's opponent.
    """

    scenario: str
    fraction: float = 1.0
    max_seconds: float | None = None
    opponent: str | None = None

    def __post_init__(self) -> None:
        from learners.scenarios import SCENARIOS

        if self.scenario not in SCENARIOS:
            raise ValueError(f"unknown curriculum scenario {self.scenario!r}; expected one of {sorted(SCENARIOS)}")
        if not (math.isfinite(self.fraction) and self.fraction > 0):
            raise ValueError(f"stage {self.scenario!r}: fraction must be a finite number > 0, got {self.fraction!r}")
        if self.max_seconds is not None and not (math.isfinite(self.max_seconds) and self.max_seconds > 0):
            raise ValueError(f"stage {self.scenario!r}: max_seconds must be > 0 s, got {self.max_seconds!r}")


DEFAULT_CURRICULUM: tuple[CurriculumStage, ...] = (
    CurriculumStage("empty_goal", 0.3),
    CurriculumStage("goalie", 0.3),
    CurriculumStage("small_sided", 0.2),
    CurriculumStage("full", 0.2),
)
"""Score on an empty goal, then against a goalie, then small-sided games, then full games."""


def parse_curriculum(text: str) -> tuple[CurriculumStage, ...]:
    """``"empty_goal:0.3,goalie:0.3,full:0.4"`` (``scenario[:fraction[:max_seconds]]``, comma separated).

    Raises:
        ValueError: for an unknown scenario or a malformed share.
    """
    stages = []
    for part in (p.strip() for p in text.split(",")):
        if not part:
            continue
        bits = part.split(":")
        if len(bits) > 3:
            raise ValueError(f"curriculum stage {part!r}: expected scenario[:fraction[:max_seconds]]")
        try:
            fraction = float(bits[1]) if len(bits) > 1 and bits[1] else 1.0
            seconds = float(bits[2]) if len(bits) > 2 and bits[2] else None
        except ValueError:
            raise ValueError(f"curriculum stage {part!r}: fraction and max_seconds must be numbers") from None
        stages.append(CurriculumStage(bits[0], fraction, seconds))
    if not stages:
        raise ValueError(f"empty curriculum {text!r}; expected e.g. 'empty_goal:0.5,full:0.5'")
    return tuple(stages)


@dataclass(frozen=True)
class TrainConfig:
    """What to train and how (see the module docstring for the kinds).

    Attributes:
        kind: ``"a"`` (RL team), ``"b"`` (tactic parameters), ``"c"`` (play selection); aliases ``rl``,
            ``params``, ``selection``.
        opponent: The opponent: a registered team name (``idle``, ``random``, ``ballchaser``, ``scripted``,
            ``playbook``, ``formation``, ...), ``rl:path/to/model.zip`` (a frozen RL team), or for kind ``a``
            ``self`` (self-play against a pool of the learner's own snapshots).
        steps: Training budget in the kind's unit (module docstring).
        n_envs: Kind ``a``: environments stepped in parallel (1: in this process; more: worker processes).
        seed: Seed of everything (environments, network initialisation, samplers, games).
        run_name: Name of the run's directory under ``log_dir`` (default ``{kind}-{opponent}-s{seed}``).
        log_dir: Where runs are written (CSV and TensorBoard logs, checkpoints, the final artefact).
        checkpoint_every: Checkpoint period in the kind's unit (a: steps, b: generations, c: games); 0: none.
        curriculum: Kind ``a``'s stages (default :data:`DEFAULT_CURRICULUM`).
        ray_address: Evaluate games as Ray tasks: ``"local"`` starts a local cluster, anything else is passed
            to ``ray.init(address=...)`` (``"auto"``, ``"ray://host:10001"``); None: no Ray.
        field: Field preset.
        realism: Realism preset.
        team: The learner's colour in training (kind a).
        n_robots: Robots per team (default: the field's).
        reward_shaping: Kind ``a``: weights of the env's shaping terms (default :data:`DEFAULT_SHAPING`).
        self_play_every: Kind ``a``: steps between snapshots into the self-play pool.
        pool_size: Kind ``a``: snapshots kept in the pool (oldest dropped).
        game_seconds: Kinds ``b``/``c``: length of each game (simulated s, both halves).
        population: Kind ``b``: CEM candidates per generation.
        games_per_candidate: Kind ``b``: games per candidate (the same seeds for every candidate of a generation).
        elite_fraction: Kind ``b``: share of candidates that refit the sampling distribution.
        eval_games: Games of the final comparison with the defaults (b, c) or of the final evaluation (a).
        ppo: Kind ``a``: PPO keyword overrides (``n_steps``, ``batch_size``, ``learning_rate``, ...).
        vec_env: Kind ``a``: ``"auto"`` (DummyVecEnv for one env, SubprocVecEnv for more), ``"dummy"``,
            ``"subproc"``.
        progress: Show progress bars.
        control: Kind ``a``: what the policy drives — ``"team"`` (every robot at once, from all the team's
            observation vectors) or ``"attacker"`` (one robot, from its own vector: a single learning robot in
            the scenarios, teammates parked; as a team the robot nearest the ball, the others still). Saved in the
            model's metadata; :class:`~learners.policy.RLTeam` plays the same way.
        action_repeat: Kind ``a``: control periods (1/60 s) every policy action is held for (4: decisions at
            15 Hz). ``steps``, ``checkpoint_every`` and ``self_play_every`` stay in control periods (PPO sees
            ``steps / action_repeat`` decisions). Saved in the model's metadata and honoured by ``RLTeam``.
        features: Kind ``a``: ``"raw"`` (the env's observation vectors) or ``"egocentric"`` (every robot's vector
            followed by the ball and their goal in its own frame, :mod:`learners.features`). Saved in the model's
            metadata and computed the same way by ``RLTeam``.
        reference: Kind ``a``: a registered team (e.g. ``ballchaser``) also evaluated on the final evaluation's
            scenario episodes (same seeds; at 60 Hz; with ``control="attacker"`` only its attacker acts), or
            None.
        support: Kind ``a`` with ``control="attacker"``: a team (e.g. ``"scripted"``, acting from vector
            observations) that plays our other robots in ``full`` episodes — the learned attacker is then the
            field robot nearest the ball (never robot 0, the support team's goalie) and its action replaces the
            support team's command for it. Saved in the model's metadata: ``rl:`` plays the model the same way.
        init_model: Kind ``a``: start from this model's weights (a ``.zip`` of ``learners.train`` with the same
            control, features and action repeat), e.g. to fine-tune an attacker inside a team.
        torch_threads: Kind ``a``: torch's intra-op threads in the learner's process (1 is fastest for these small
            networks on a busy machine: measured 0.09 k steps/s with 2 threads against 0.78 k with 1 on the
            project's 2-core machine).
    """

    kind: str = "a"
    opponent: str = "scripted"
    steps: int = 100_000
    n_envs: int = 1
    seed: int = 0
    run_name: str | None = None
    log_dir: Path = Path("runs")
    checkpoint_every: int = 0
    curriculum: tuple[CurriculumStage, ...] = DEFAULT_CURRICULUM
    ray_address: str | None = None
    field: str = "cmdragons2002"
    realism: str = "cmdragons2002"
    team: str = "blue"
    n_robots: int | None = None
    reward_shaping: Mapping[str, float] = dc_field(default_factory=lambda: dict(DEFAULT_SHAPING))
    self_play_every: int = 20_000
    pool_size: int = 8
    game_seconds: float = 60.0
    population: int = 8
    games_per_candidate: int = 2
    elite_fraction: float = 0.25
    eval_games: int = 4
    ppo: Mapping[str, Any] = dc_field(default_factory=dict)
    vec_env: str = "auto"
    progress: bool = True
    control: str = "team"
    action_repeat: int = 1
    features: str = "raw"
    reference: str | None = None
    support: str | None = None
    init_model: str | None = None
    torch_threads: int = 1

    def __post_init__(self) -> None:
        kind = _KIND_ALIASES.get(str(self.kind).lower(), str(self.kind).lower())
        if kind not in KINDS:
            raise ValueError(f"unknown kind {self.kind!r}; expected one of {KINDS} (or {sorted(_KIND_ALIASES)})")
        object.__setattr__(self, "kind", kind)
        object.__setattr__(self, "log_dir", Path(self.log_dir))
        object.__setattr__(self, "curriculum", tuple(self.curriculum))
        if not isinstance(self.opponent, str) or not self.opponent:
            raise ValueError(f"opponent must be a team name, got {self.opponent!r}")
        if self.opponent == "self" and kind != "a":
            raise ValueError("opponent 'self' (self-play) is for kind 'a' only")
        for name in ("steps", "n_envs", "population", "games_per_candidate", "pool_size", "torch_threads",
                     "action_repeat"):  # fmt: skip
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ValueError(f"{name} must be a positive int, got {v!r}")
        for name in ("checkpoint_every", "eval_games", "self_play_every"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise ValueError(f"{name} must be an int >= 0, got {v!r}")
        if not (math.isfinite(self.game_seconds) and self.game_seconds > 0):
            raise ValueError(f"game_seconds must be > 0 s, got {self.game_seconds!r}")
        if not 0 < self.elite_fraction <= 1:
            raise ValueError(f"elite_fraction must be in (0, 1], got {self.elite_fraction!r}")
        if self.vec_env not in ("auto", "dummy", "subproc"):
            raise ValueError(f"vec_env must be 'auto', 'dummy' or 'subproc', got {self.vec_env!r}")
        from learners.scenarios import CONTROLS

        if self.control not in CONTROLS:
            raise ValueError(f"control must be one of {CONTROLS}, got {self.control!r}")
        from learners.features import FEATURES

        if self.features not in FEATURES:
            raise ValueError(f"features must be one of {FEATURES}, got {self.features!r}")
        if self.reference is not None and (not isinstance(self.reference, str) or not self.reference):
            raise ValueError(f"reference must be a team name or None, got {self.reference!r}")
        if self.support is not None:
            if not isinstance(self.support, str) or not self.support:
                raise ValueError(f"support must be a team name or None, got {self.support!r}")
            if self.control != "attacker":
                raise ValueError(f"support {self.support!r} needs control='attacker' (the support team plays the "
                                 f"other robots), got control={self.control!r}")  # fmt: skip
        if self.init_model is not None and (not isinstance(self.init_model, str) or not self.init_model):
            raise ValueError(f"init_model must be a model path or None, got {self.init_model!r}")
        if self.team not in ("blue", "yellow"):
            raise ValueError(f"team must be 'blue' or 'yellow', got {self.team!r}")
        if kind == "a" and not self.curriculum:
            raise ValueError("kind 'a' needs at least one curriculum stage")
        from sslenv.soccer.env import SHAPING_TERMS

        unknown = set(self.reward_shaping) - set(SHAPING_TERMS)
        if unknown:
            raise ValueError(f"unknown reward_shaping terms {sorted(unknown)}; expected some of {SHAPING_TERMS}")

    @property
    def name(self) -> str:
        """The run's name (``run_name``, or ``{kind}-{opponent}-s{seed}`` made file-safe)."""
        if self.run_name:
            return self.run_name
        return re.sub(r"[^A-Za-z0-9_.-]+", "_", f"{self.kind}-{Path(self.opponent).stem}-s{self.seed}")

    @property
    def run_dir(self) -> Path:
        """``log_dir / name``."""
        return self.log_dir / self.name

    def stage_steps(self) -> list[int]:
        """Kind ``a``: environment steps of each curriculum stage (they add up to ``steps``)."""
        total = sum(s.fraction for s in self.curriculum)
        bounds = [round(self.steps * sum(s.fraction for s in self.curriculum[: k + 1]) / total) for k in
                  range(len(self.curriculum))]  # fmt: skip
        return [b - a for a, b in zip([0, *bounds[:-1]], bounds)]

    def replace(self, **changes: Any) -> TrainConfig:
        """A copy with ``changes``."""
        return replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict."""
        d = asdict(self)
        d["log_dir"] = str(self.log_dir)
        d["curriculum"] = [asdict(s) for s in self.curriculum]
        d["reward_shaping"] = dict(self.reward_shaping)
        d["ppo"] = dict(self.ppo)
        return d

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> TrainConfig:
        """The inverse of :meth:`to_dict` (unknown keys raise ``ValueError``)."""
        known = {f.name for f in fields(cls)}
        unknown = set(data) - known
        if unknown:
            raise ValueError(f"unknown TrainConfig keys {sorted(unknown)}; expected some of {sorted(known)}")
        d = dict(data)
        if "curriculum" in d:
            stages: Sequence[Any] = d["curriculum"]
            d["curriculum"] = tuple(s if isinstance(s, CurriculumStage) else CurriculumStage(**s) for s in stages)
        return cls(**d)

    def save(self, path: str | Path) -> Path:
        """Write the config as JSON."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.to_dict(), indent=2))
        return path
