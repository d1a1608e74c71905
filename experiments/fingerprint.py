"""The action fingerprint: a digest of every action two teams send over the first seconds of a seeded game.

For work that must not change how a team plays (speed work, refactors): the same fingerprint before and after
means the same games, bit for bit. ``ssl-soccer fingerprint`` prints it. Compiled kernels and their pure-Python
fallbacks (``SSL_SOCCER_JIT=0``) must agree too; check both when a kernel changed.
"""

from __future__ import annotations

import hashlib

import numpy as np

from sslenv.policies import team_observation
from sslenv.soccer.env import SSLSoccerEnv

__all__ = ["action_fingerprint"]


def action_fingerprint(
    blue: str = "playbook",
    yellow: str = "playbook",
    seconds: float = 20.0,
    seed: int = 0,
    field: str = "cmdragons2002",
    realism: str = "cmdragons2002",
) -> str:
    """16 hex digits: the BLAKE2b digest of the actions (as float64 bytes, in agent order) of ``seconds`` of a
    game seeded as :func:`experiments.match.play_match` seeds one (env ``seed``, teams ``seed + 1`` and ``+ 2``).

    Raises:
        ValueError: for a duration that is not > 0, or unknown teams or presets.
    """
    if not (isinstance(seconds, (int, float)) and seconds > 0):
        raise ValueError(f"seconds must be > 0, got {seconds!r}")
    import experiments  # noqa: F401  (registers the experiment teams)
    import playbook_agent  # noqa: F401  (registers the playbook teams)
    from experiments.match import seeded_teams

    env = SSLSoccerEnv(
        field=field,
        realism=realism,
        half_duration_s=max(300.0, float(seconds)),
        observe={"blue": team_observation(blue), "yellow": team_observation(yellow)},
    )
    try:
        teams, agents = seeded_teams(env, blue, yellow, seed)
        obs, _ = env.reset(seed=seed)
        digest = hashlib.blake2b(digest_size=8)
        for _ in range(int(round(seconds / env.physics_config.dt))):
            if not env.agents:
                break
            actions: dict[str, np.ndarray] = {}
            for team, policy in teams.items():
                actions.update(policy.act({a: obs[a] for a in agents[team] if a in obs}))
            ordered = {a: actions[a] for a in env.agents if a in actions}
            for action in ordered.values():
                digest.update(np.asarray(action, dtype=np.float64).tobytes())
            obs, *_ = env.step(ordered)
        return digest.hexdigest()
    finally:
        env.close()
