"""Optional learning on top of the environments (issue 8, SPEC §16; see docs/learners.md).

* ``learners.config`` — :class:`~learners.config.TrainConfig` (kinds ``a`` RL team, ``b`` tactic parameters,
  ``c`` play selection);
* ``learners.train`` — ``train(config) -> Path``;
* ``learners.scenarios`` — the curriculum's scenarios and ``ScenarioEnv``;
* ``learners.policy`` — ``RLTeam`` (``rl:model.zip``), model metadata, ``register_rl_teams()``;
* ``learners.tuning`` — ``TunedPlaybookTeam`` and the CEM; ``learners.selection`` — ``BanditSelector``;
* ``learners.games`` / ``learners.ray_eval`` — seeded games, serially or as Ray tasks.

Importing this package imports none of them (and so neither torch, Stable-Baselines3 nor Ray).
"""
