"""Collect an opponent model from simulated games, and draw it the way the paper's figure 5 does.

* :func:`collect` plays games between an observing team (blue) and the opponent (yellow) in the embedded
  simulator and feeds the observer's team-frame world model (a
  :class:`~playbook_agent.world.WorldModelBuilder` on the blue team's detection frames, the same tracker the
  playbook team uses) into an :class:`~playbook_agent.opponent_model.OpponentModel`, with the referee's goalie
  id.
* :func:`plot_model` writes the figures: raw positions (points per robot, figure 5 left), the occupancy
  histogram (darker = more occupied, figure 5 right) with the estimated circles and static spots drawn in,
  the lanes of movement as arrows over the moving time, and the speed and acceleration histograms with the
  estimated limits.

Example::

    model = collect("circle-defenders", games=1, seconds=120, seed=0)
    plot_model(model, "docs", prefix="opponent_model")
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from playbook_agent.opponent_model import OpponentModel, OpponentModelConfig
from playbook_agent.opponent_model import estimates as est
from playbook_agent.world import WorldModelBuilder, default_tracker_config, goalie_ids
from sslenv.field import FieldGeometry
from sslenv.policies import TeamContext, TeamPolicy, make_team
from sslenv.soccer.env import SSLSoccerEnv
from sslenv.types import Team

__all__ = ["collect", "plot_model", "draw_field"]

TeamSpec = str | Callable[[TeamContext], TeamPolicy]


def _build(spec: TeamSpec, context: TeamContext) -> TeamPolicy:
    if isinstance(spec, str):
        import experiments.opponents  # noqa: F401  (registers the fixed-strategy opponents)

        return make_team(spec, context)
    return spec(context)


def collect(
    opponent: TeamSpec,
    games: int = 1,
    seconds: float = 120.0,
    seed: int = 0,
    observer: TeamSpec = "scripted",
    field: str = "cmdragons2002",
    realism: str = "cmdragons2002",
    model: OpponentModel | None = None,
    config: OpponentModelConfig | None = None,
    name: str | None = None,
    env_kwargs: Mapping[str, Any] | None = None,
    reset_options: Mapping[str, Any] | None = None,
) -> OpponentModel:
    """Play ``games`` games of ``seconds`` each (one half, no half time) and return the model of the opponent.

    Args:
        opponent: The opponent (yellow): a registered team name or a factory ``context → team`` (e.g.
            ``lambda c: CircleDefendersTeam(c, speed_limit=1.5)``).
        games: Games (each a new episode of the environment with seed ``seed + game``; the model keeps its
            data and only restarts the per-robot continuity).
        seconds: Simulated seconds per game.
        seed: Seed (the teams get ``seed + 1`` and ``seed + 2``, plus the game).
        observer: The observing team (blue), likewise; it must observe vectors (the default ``"scripted"``
            moves the ball around the field, like the paper's hand-moved ball).
        field: Field preset.
        realism: Realism preset (the model sees the opponents through the observer's tracker).
        model: Continue this model instead of a new one.
        config: Parameters of a new model.
        name: The model's name (default the opponent's name, or ``"opponent"`` for a factory).
        env_kwargs: More :class:`~sslenv.soccer.env.SSLSoccerEnv` keywords (e.g. ``referee=``).
        reset_options: ``env.reset`` options of every game.
    """
    if games < 1 or not seconds > 0:
        raise ValueError(f"games must be >= 1 and seconds > 0, got {games!r} and {seconds!r}")
    kwargs = dict(env_kwargs or {})
    kwargs.setdefault("observe", "vector")
    env = SSLSoccerEnv(field=field, realism=realism, half_duration_s=float(seconds) + 1.0, **kwargs)
    if model is None:
        label = name if name is not None else (opponent if isinstance(opponent, str) else "opponent")
        model = OpponentModel(env.field, config, label)
    blue_ctx = TeamContext.from_env(env, Team.BLUE)
    blue = _build(observer, blue_ctx)
    yellow = _build(opponent, TeamContext.from_env(env, Team.YELLOW))
    tracker = default_tracker_config(blue_ctx.control_dt, blue_ctx.ball_decel)
    agents = {t: [a for a in env.possible_agents if a.startswith(t.value + "_")] for t in Team}
    steps = int(round(seconds / env.physics_config.dt))
    for game in range(games):
        builder = WorldModelBuilder(Team.BLUE, env.field, env.n_blue, len(agents[Team.YELLOW]), tracker)
        obs, _ = env.reset(seed=seed + game, options=dict(reset_options) if reset_options else None)
        blue.reset(seed + 1 + game)
        yellow.reset(seed + 2 + game)
        model.new_episode()
        for _ in range(steps):
            if not env.agents:
                break
            actions = blue.act({a: obs[a] for a in agents[Team.BLUE] if a in obs})
            actions.update(yellow.act({a: obs[a] for a in agents[Team.YELLOW] if a in obs}))
            obs, *_ = env.step({a: actions[a] for a in env.agents if a in actions})
            match = env.match
            ref = match.referee.state
            frames = [f.to_detection_frame(env.n_blue) for f in match.frames]
            world = builder.update(frames, None, match.time, ref.defends_positive_x(Team.BLUE))
            model.update(world, their_goalie=goalie_ids(ref, Team.BLUE)[1])
    env.close()
    return model


# ------------------------------------------------------------------------------------------------ drawing


def draw_field(ax: Any, field: FieldGeometry, color: str = "0.35") -> None:
    """Field lines (team frame: our goal at −x), goals, defense areas and the centre circle on ``ax``."""
    from matplotlib.patches import Circle, Rectangle

    hl, hw = field.half_length, field.half_width
    kw = {"fill": False, "edgecolor": color, "linewidth": 1.0}
    ax.add_patch(Rectangle((-hl, -hw), 2 * hl, 2 * hw, **kw))
    ax.plot([0, 0], [-hw, hw], color=color, linewidth=1.0)
    ax.add_patch(Circle((0, 0), field.center_circle_radius, **kw))
    for sign in (-1, 1):
        x_line = sign * hl
        ax.add_patch(
            Rectangle(
                (x_line if sign < 0 else x_line - field.defense_depth, -field.defense_width / 2),
                field.defense_depth,
                field.defense_width,
                **kw,
            )
        )
        ax.add_patch(
            Rectangle(
                (x_line - (field.goal_depth if sign < 0 else 0.0), -field.goal_width / 2),
                field.goal_depth,
                field.goal_width,
                fill=True,
                facecolor="0.8",
                edgecolor=color,
            )
        )
    bl, bw = field.boundary_half_length, field.boundary_half_width
    ax.set_xlim(-bl - 0.05, bl + 0.05)
    ax.set_ylim(-bw - 0.05, bw + 0.05)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m, team frame: our goal at −x)")
    ax.set_ylabel("y (m)")


def _overlay_estimates(ax: Any, model: OpponentModel, roles: est.RoleStructure) -> None:
    from matplotlib.patches import Circle

    gx = model.field.half_length
    for r in roles.roles:
        if r.role == "circle" and r.radius is not None:
            ax.add_patch(Circle((gx, 0.0), r.radius, fill=False, edgecolor="tab:red", linestyle="--", linewidth=1.2))
            ax.text(gx - r.radius, 0.04, f"r={r.radius:.2f}", color="tab:red", fontsize=8, ha="right")
    for p in est.static_positions(model):
        ax.plot(p.x, p.y, marker="x", color="tab:blue", markersize=9, mew=2)


def plot_model(model: OpponentModel, out_dir: str | Path, prefix: str = "opponent_model", dpi: int = 110) -> list[Path]:
    """Write the figure-5-style images of ``model`` into ``out_dir``; returns their paths:
    ``<prefix>_positions.png``, ``_occupancy.png``, ``_lanes.png`` and ``_speeds.png``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    field = model.field
    roles = est.role_structure(model)
    label = {r.robot_id: r.role + (f" r={r.radius:.2f}" if r.radius else "") for r in roles.roles}
    title = model.name or "opponent"
    size = (7.0, 7.0 * field.boundary_half_width / field.boundary_half_length * 0.9 + 0.6)
    paths: list[Path] = []

    # positions (figure 5, left)
    fig, ax = plt.subplots(figsize=size)
    draw_field(ax, field)
    for rid, pts in model.position_log().items():
        if len(pts):
            ax.plot(pts[:, 0], pts[:, 1], ".", markersize=2.5, label=f"{rid}: {label.get(rid, '?')}")
    ax.legend(loc="upper left", fontsize=7, markerscale=4, framealpha=0.8)
    ax.set_title(f"{title}: positions (last {model.config.position_log} samples)")
    paths.append(_save(fig, out / f"{prefix}_positions.png", dpi))

    # occupancy (figure 5, right): darker = more occupied
    fig, ax = plt.subplots(figsize=size)
    occ = model.occupancy_grid()
    x0, x1, y0, y1 = model.grid.extent
    from matplotlib.colors import PowerNorm

    shown = np.where(occ > 0, occ, np.nan)
    top = float(np.nanmax(shown)) if np.isfinite(shown).any() else 1.0
    im = ax.imshow(
        shown.T,
        origin="lower",
        extent=(x0, x1, y0, y1),
        cmap="Greys",
        norm=PowerNorm(0.5, vmin=0.0, vmax=top),  # square-root scale: the goalie's cell does not wash out the rest
        interpolation="nearest",
    )
    draw_field(ax, field, color="tab:green")
    _overlay_estimates(ax, model, roles)
    fig.colorbar(im, ax=ax, shrink=0.75, label="seconds per 0.1 m cell (decayed; square-root scale)")
    ax.set_title(f"{title}: occupancy — {roles.summary}", fontsize=9)
    paths.append(_save(fig, out / f"{prefix}_occupancy.png", dpi))

    # lanes of movement
    fig, ax = plt.subplots(figsize=size)
    wgt, vx, vy, _ = model.lane_grid()
    im = ax.imshow(
        np.where(wgt > 0, wgt, np.nan).T, origin="lower", extent=(x0, x1, y0, y1), cmap="Blues", interpolation="nearest"
    )
    draw_field(ax, field)
    xs, ys = model.grid.centres()
    keep = wgt >= max(0.2, 0.02 * float(wgt.max()) if wgt.size else 0.0)
    speed = np.hypot(vx, vy)
    with np.errstate(invalid="ignore", divide="ignore"):
        ux = np.where(speed > 0, vx / speed, 0.0)
        uy = np.where(speed > 0, vy / speed, 0.0)
    ax.quiver(xs[keep], ys[keep], ux[keep], uy[keep], speed[keep], cmap="autumn_r", scale=30, width=0.004)
    for p in est.recurring_paths(model)[:6]:
        pts = np.asarray(p.points)
        ax.plot(pts[:, 0], pts[:, 1], "-", color="tab:purple", linewidth=1.5, alpha=0.7)
    fig.colorbar(im, ax=ax, shrink=0.75, label="moving seconds per cell")
    ax.set_title(f"{title}: lanes (mean direction per cell; purple: recurring paths)", fontsize=9)
    paths.append(_save(fig, out / f"{prefix}_lanes.png", dpi))

    # speed and acceleration histograms
    caps = est.capabilities(model)
    ids = model.robot_ids
    fig, axes = plt.subplots(2, 1, figsize=(7.0, 6.0))
    for rid in ids:
        edges, h = model.speed_histogram(rid)
        axes[0].stairs(h, edges, label=f"{rid}: max {caps[rid].max_speed:.2f} m/s")
        edges, h = model.accel_histogram(rid)
        axes[1].stairs(h, edges, label=f"{rid}: max {caps[rid].max_accel:.2f} m/s²")
    axes[0].set_xlabel("speed (m/s)")
    axes[1].set_xlabel("acceleration (m/s²)")
    for a in axes:
        a.set_ylabel("seconds")
        a.set_yscale("log")
        a.legend(fontsize=7)
    axes[0].set_title(
        f"{title}: speed and acceleration histograms (max: 98th pct of the moving speeds, 90th of the accelerations)",
        fontsize=9,
    )
    fig.tight_layout()
    paths.append(_save(fig, out / f"{prefix}_speeds.png", dpi))
    return paths


def _save(fig: Any, path: Path, dpi: int) -> Path:
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return path
