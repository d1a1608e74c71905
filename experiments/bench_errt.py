"""Path-planner benchmark: ERRT (with its waypoint cache) against plain RRT (SPEC §9).

**Static scenes.** A fixed, seeded suite, dealt round-robin into seven classes (scene ``i`` is class
``i mod 7``); every scene is planned once by a fresh :class:`ERRTPlanner` and a fresh :class:`RRTPlanner`
with the same seed (on a static scene the cache only matters across replans, so this is a like-for-like check
that the cache-biased sampling costs nothing on a first plan):

- ``open``: 0–3 robots on the 2002 field;
- ``crowded_5v5``: the 9 other robots (4 teammates, 4 opponents, their goalie) and the ball anywhere on the
  2002 field, no two robots closer than 0.18 m (their bodies do not overlap);
- ``crowded_6v6``: the 11 other robots and the ball in a 2002-sized window (2.8 m × 2.3 m) of the division B
  field, the window being the planning bounds;
- ``wall_goal``: start and goal within 0.02–0.12 m of a side wall with robots along it, or (every other scene)
  the goal just in front of a defense area with the goal boxes, that defense area, a goalie and defenders;
- ``narrow_gap``: a row of opponents, bodies touching, across the whole field with one gap 0.19–0.24 m wide
  between bodies (a robot is 0.18 m), start on one side, goal on the other;
- ``start_inside``: a crowded 5v5 scene with the start inside a robot's clearance disc;
- ``unreachable``: the goal enclosed by a sealed ring of opponents, plus a few robots elsewhere.

Radii follow :func:`~playbook_agent.navigation.obstacles.obstacles_from_world` (the SPEC §9 clearances, used
as the planner's configuration-space radii): teammates 0.11 m, opponents 0.10 m, the goalie 0.14 m, the ball
0.06 m; goals (and defense areas) are boxes grown by the robot radius, the bounds are the wall minus 0.09 m.

Per class and planner: success (status ``trivial`` or ``reached``; for ``unreachable`` the correct outcome is a
``partial`` path that ends nearer the goal than the start without a collision, reported separately and used
for that class's check), collisions (any returned raw or smoothed segment not free, the escape segment aside),
nodes expanded (mean), plan time median and p99 (``PlanResult.time_s``, ms), and the length of the smoothed
path over the true shortest path, for the scenes both planners reached. The shortest path is Dijkstra on a
fine visibility graph: start, goal, 48 points on every circle (on a polygon circumscribing the circle, pushed
out a further 0.1 mm, so every chord between neighbours is free) and the box corners, with an edge wherever
:meth:`Obstacles.segments_free` holds. The polygon overestimates an arc by at most ``1/cos(π/48) − 1 ≈ 0.2 %``.
For a start inside an obstacle the escape segment is added to the shortest path from the escape point.

**Replanning.** Sequences at 60 Hz on the 2002 field: start at one end, goal at the other, the 9 other robots
starting in the middle third within 0.4 m of the start–goal line, with random constant velocities of 0–2 m/s
(uniform speed and heading), bouncing off the bounds. One
persistent planner per sequence and planner type; each drives its own robot, which moves toward the previous
plan's waypoint by at most 2 m/s · dt per frame. Per frame: nodes, success and plan time.

Checks: ERRT success >= RRT success in every class; replanning RRT nodes / ERRT nodes >= 2; mean smoothed
length ratio (ERRT, all both-reached scenes, the trivial ones with their exact 1.0 included) <= 1.15; ERRT plan
time p99 <= 2 ms and median <= 0.3 ms over all static plans and replanning frames.

The RRT side is :class:`RRTPlanner`, the plain goal-biased RRT of SPEC §9 (no cache, no goal connection). ERRT's
deviations from the 2002 paper — goal connection, fresh random states in empty cache slots, the stale-cache
fallback — and what each contributes to these figures are in :mod:`playbook_agent.navigation.errt`. Both planners
of a scene or frame plan on the same :class:`Obstacles` object, ERRT first: it pays for the set's short-segment
grid, which RRT then reuses, so RRT's times are, if anything, flattered.

Run: ``python -m experiments.bench_errt [--picture errt.png]``.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from experiments.bench import check
from playbook_agent.navigation import (
    ERRTPlanner,
    Obstacles,
    PlanResult,
    RRTPlanner,
    defense_area_boxes,
    field_bounds,
    goal_boxes,
    path_length,
)
from sslenv.field import get_field

__all__ = ["CLASSES", "Scene", "bench_errt", "make_scene", "shortest_path_length", "visibility_graph"]

CLASSES = ("open", "crowded_5v5", "crowded_6v6", "wall_goal", "narrow_gap", "start_inside", "unreachable")
"""The static scene classes, in the round-robin order scenes are dealt into."""

ROBOT_RADIUS = 0.09
TEAMMATE, OPPONENT, GOALIE, BALL = 0.11, 0.10, 0.14, 0.06
RADII_5V5 = (TEAMMATE,) * 4 + (OPPONENT,) * 4 + (GOALIE,)
RADII_6V6 = (TEAMMATE,) * 5 + (OPPONENT,) * 5 + (GOALIE,)
DT = 1.0 / 60.0
MAX_SPEED = 2.0  # m/s, obstacles and the planning robot

F02 = get_field("cmdragons2002")
FB = get_field("division_b")
B02 = field_bounds(F02, ROBOT_RADIUS)
BOXES02 = goal_boxes(F02, ROBOT_RADIUS)

Point = tuple[float, float]


@dataclass(frozen=True)
class Scene:
    """One static planning problem.

    Attributes:
        kind: The scene class (one of :data:`CLASSES`).
        obstacles: The obstacles, with bounds.
        start: Start (m).
        goal: Goal (m).
        seed: The planners' seed.
    """

    kind: str
    obstacles: Obstacles
    start: Point
    goal: Point
    seed: int


# ---------------------------------------------------------------------- scene generation


def _uniform(rng: np.random.Generator, box: Sequence[float]) -> np.ndarray:
    return np.array([rng.uniform(box[0], box[2]), rng.uniform(box[1], box[3])])


def _place(
    rng: np.random.Generator, n: int, box: Sequence[float], taken: Sequence[np.ndarray] = (), gap: float = 0.18
) -> list[np.ndarray]:
    """``n`` robot centres uniform in ``box``, no two (nor one and a ``taken`` centre) closer than ``gap``."""
    out: list[np.ndarray] = []
    for _ in range(n):
        for _ in range(200):
            p = _uniform(rng, box)
            if all(math.dist(p, q) >= gap for q in (*taken, *out)):
                break
        out.append(p)
    return out


def _free_point(
    rng: np.random.Generator,
    obs: Obstacles,
    box: Sequence[float],
    away_from: Point | None = None,
    min_dist: float = 0.0,
) -> Point:
    """A free point uniform in ``box``, at least ``min_dist`` from ``away_from`` (best effort after 500 draws)."""
    p = _uniform(rng, box)
    for _ in range(500):
        if obs.point_free(p) and (away_from is None or math.dist(p, away_from) >= min_dist):
            break
        p = _uniform(rng, box)
    return (float(p[0]), float(p[1]))


def _shrink(box: Sequence[float], d: float) -> tuple[float, float, float, float]:
    return (box[0] + d, box[1] + d, box[2] - d, box[3] - d)


def _obs(
    centres: Sequence[np.ndarray], radii: Sequence[float], boxes: np.ndarray, bounds: Sequence[float]
) -> Obstacles:
    c = np.asarray(centres, dtype=float).reshape(-1, 2)
    return Obstacles.from_circles(c, list(radii), boxes, tuple(float(v) for v in bounds))  # type: ignore[arg-type]


def _crowd_5v5(rng: np.random.Generator) -> tuple[list[np.ndarray], list[float]]:
    robots = _place(rng, 9, _shrink(B02, 0.02))
    ball = _uniform(rng, _shrink(B02, 0.05))
    return [*robots, ball], [*RADII_5V5, BALL]


def make_scene(kind: str, rng: np.random.Generator, seed: int) -> Scene:
    """One scene of class ``kind`` drawn from ``rng`` (see the module docstring)."""
    field_box = _shrink(B02, 0.02)
    if kind == "open":
        n = int(rng.integers(0, 4))
        robots = _place(rng, n, field_box)
        obs = _obs(robots, [OPPONENT] * n, BOXES02, B02)
        start = _free_point(rng, obs, field_box)
        goal = _free_point(rng, obs, field_box, start, 1.0)
    elif kind == "crowded_5v5":
        centres, radii = _crowd_5v5(rng)
        obs = _obs(centres, radii, BOXES02, B02)
        start = _free_point(rng, obs, field_box)
        goal = _free_point(rng, obs, field_box, start, 1.0)
    elif kind == "crowded_6v6":
        full = field_bounds(FB, ROBOT_RADIUS)
        w, h = F02.length, F02.width
        cx = rng.uniform(full[0] + w / 2, full[2] - w / 2)
        cy = rng.uniform(full[1] + h / 2, full[3] - h / 2)
        window = _shrink((cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2), ROBOT_RADIUS)
        box = _shrink(window, 0.02)
        robots = _place(rng, 11, box)
        ball = _uniform(rng, _shrink(window, 0.05))
        obs = _obs([*robots, ball], [*RADII_6V6, BALL], goal_boxes(FB, ROBOT_RADIUS), window)
        start = _free_point(rng, obs, box)
        goal = _free_point(rng, obs, box, start, 1.0)
    elif kind == "wall_goal":
        if seed % 2 == 0:  # along a side wall
            sy = float(rng.choice([-1.0, 1.0]))
            y_of = lambda d: sy * (B02[3] - d)  # noqa: E731
            x0 = rng.uniform(-1.25, -0.2)
            x1 = rng.uniform(x0 + 1.0, 1.25)
            n_wall = int(rng.integers(2, 5))
            wall = [np.array([rng.uniform(x0 + 0.2, x1 - 0.2), y_of(rng.uniform(0.05, 0.3))]) for _ in range(n_wall)]
            others = _place(rng, 9 - n_wall, field_box, wall)
            radii = [OPPONENT] * n_wall + list(RADII_5V5[: 9 - n_wall])
            obs = _obs([*wall, *others], radii, BOXES02, B02)
            start = (float(x0), float(y_of(rng.uniform(0.02, 0.12))))
            goal = (float(x1), float(y_of(rng.uniform(0.02, 0.12))))
        else:  # in front of a goal, with the goal boxes and that defense area
            sx = float(rng.choice([-1.0, 1.0]))
            area = defense_area_boxes(F02, "theirs" if sx > 0 else "own", ROBOT_RADIUS)
            front = F02.half_length - F02.defense_depth - ROBOT_RADIUS  # |x| of the area's front face
            goalie = np.array([sx * (F02.half_length - 0.12), rng.uniform(-0.25, 0.25)])
            defenders = _place(
                rng,
                3,
                (min(sx * (front - 0.35), sx * (front - 0.1)), -0.6, max(sx * (front - 0.35), sx * (front - 0.1)), 0.6),
            )
            others = _place(rng, 5, field_box, [goalie, *defenders])
            obs = _obs(
                [goalie, *defenders, *others],
                [GOALIE, OPPONENT, OPPONENT, OPPONENT, *RADII_5V5[:5]],
                np.vstack([BOXES02, area]),
                B02,
            )
            gbox = (
                min(sx * (front - 0.25), sx * (front - 0.02)),
                -0.5,
                max(sx * (front - 0.25), sx * (front - 0.02)),
                0.5,
            )
            goal = _free_point(rng, obs, gbox)
            if rng.random() < 0.5:  # from beside the defense area: its box is in the way
                sbox = (min(sx * 1.0, sx * 1.25), 0.65, max(sx * 1.0, sx * 1.25), 1.0)
                if rng.random() < 0.5:
                    sbox = (sbox[0], -1.0, sbox[2], -0.65)
            else:
                sbox = field_box
            start = _free_point(rng, obs, sbox, goal, 0.8)
    elif kind == "narrow_gap":
        x_row = rng.uniform(-0.4, 0.4)
        y_gap = rng.uniform(-0.7, 0.7)
        body_gap = rng.uniform(0.19, 0.24)
        half = (2 * ROBOT_RADIUS + body_gap) / 2  # gap centre to the neighbouring robot centres
        ys: list[float] = []
        for lo, hi in ((y_gap + half, B02[3]), (y_gap - half, B02[1])):
            n = math.ceil(abs(hi - lo) / (2 * ROBOT_RADIUS)) + 1
            ys.extend(np.linspace(lo, hi, n).tolist())
        robots = [np.array([x_row + rng.uniform(-0.02, 0.02), y]) for y in ys]
        obs = _obs(robots, [OPPONENT] * len(robots), BOXES02, B02)
        start = _free_point(rng, obs, (B02[0] + 0.05, B02[1] + 0.05, x_row - 0.3, B02[3] - 0.05))
        goal = _free_point(rng, obs, (x_row + 0.3, B02[1] + 0.05, B02[2] - 0.05, B02[3] - 0.05))
    elif kind == "start_inside":
        centres, radii = _crowd_5v5(rng)
        k = int(rng.integers(0, len(centres)))
        c = centres[k]
        ang = math.atan2(-c[1], -c[0]) + rng.uniform(-1.0, 1.0)  # roughly toward the field centre: inside bounds
        depth = rng.uniform(0.2, 0.9) * radii[k]
        s = c + depth * np.array([math.cos(ang), math.sin(ang)])
        obs = _obs(centres, radii, BOXES02, B02)
        start = (float(s[0]), float(s[1]))
        goal = _free_point(rng, obs, field_box, start, 1.0)
    elif kind == "unreachable":
        centre = _uniform(rng, (-0.9, -0.6, 0.9, 0.6))
        ring_r = rng.uniform(0.2, 0.3)
        n = math.ceil(2 * math.pi * ring_r / 0.15)  # chords of <= 0.15 m between 0.10 m discs: sealed
        a0 = rng.uniform(0, 2 * math.pi)
        ring = [
            centre + ring_r * np.array([math.cos(a0 + 2 * math.pi * i / n), math.sin(a0 + 2 * math.pi * i / n)])
            for i in range(n)
        ]
        others = _place(rng, int(rng.integers(2, 6)), field_box, [centre], gap=ring_r + 0.3)
        obs = _obs([*ring, *others], [OPPONENT] * (n + len(others)), BOXES02, B02)
        g = centre + rng.uniform(-0.04, 0.04, 2)
        goal = (float(g[0]), float(g[1]))
        start = _free_point(rng, obs, field_box, goal, 1.0)
    else:
        raise ValueError(f"unknown scene class {kind!r}")
    return Scene(kind, obs, start, goal, seed)


def static_suite(scenes: int, seed: int) -> list[Scene]:
    """The fixed suite: scene ``i`` is class ``CLASSES[i % 7]``, drawn from ``default_rng((seed, i))``."""
    return [
        make_scene(CLASSES[i % len(CLASSES)], np.random.default_rng((seed, i)), seed * 1_000_003 + i)
        for i in range(scenes)
    ]


# ---------------------------------------------------------------------- true shortest path


def visibility_graph(
    obstacles: Obstacles, start: Sequence[float], goal: Sequence[float], per_circle: int = 48
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The fine visibility graph of a scene.

    Nodes: start (index 0), goal (index 1), ``per_circle`` points on a polygon circumscribing every inflated
    circle (pushed out 0.1 mm more) and the box corners (0.1 mm out diagonally), those not free dropped.

    Args:
        obstacles: The obstacles.
        start: Start (m).
        goal: Goal (m).
        per_circle: Samples per circle.

    Returns:
        ``(nodes (N, 2), edges (E, 2) index pairs, lengths (E,))``.
    """
    pts = [np.asarray(start, float).reshape(1, 2), np.asarray(goal, float).reshape(1, 2)]
    r_eff = obstacles.radii + obstacles.margin
    if r_eff.size:
        ang = np.linspace(0.0, 2 * math.pi, per_circle, endpoint=False)
        ring = np.stack([np.cos(ang), np.sin(ang)], axis=1)
        rad = r_eff / math.cos(math.pi / per_circle) + 1e-4
        cand = (obstacles.centers[:, None, :] + rad[:, None, None] * ring[None, :, :]).reshape(-1, 2)
        pts.append(cand[obstacles.point_free(cand)])
    if obstacles.boxes.size:
        e = obstacles.margin + 1e-4
        b = obstacles.boxes
        corners = np.concatenate(
            [
                np.stack([b[:, 0] - e, b[:, 1] - e], 1),
                np.stack([b[:, 2] + e, b[:, 1] - e], 1),
                np.stack([b[:, 0] - e, b[:, 3] + e], 1),
                np.stack([b[:, 2] + e, b[:, 3] + e], 1),
            ]
        )
        pts.append(corners[obstacles.point_free(corners)])
    nodes = np.concatenate(pts)
    i, j = np.triu_indices(nodes.shape[0], k=1)
    keep = np.zeros(i.shape[0], dtype=bool)
    chunk = 20_000
    for k in range(0, i.shape[0], chunk):
        keep[k : k + chunk] = obstacles.segments_free(nodes[i[k : k + chunk]], nodes[j[k : k + chunk]])
    edges = np.stack([i[keep], j[keep]], axis=1)
    lengths = np.hypot(*(nodes[edges[:, 0]] - nodes[edges[:, 1]]).T)
    return nodes, edges, lengths


def shortest_path_length(
    obstacles: Obstacles, start: Sequence[float], goal: Sequence[float], per_circle: int = 48
) -> float:
    """Length of the shortest free path from ``start`` to ``goal`` on the fine visibility graph (m; inf if none).

    Both ends should be free points. Dijkstra by :func:`scipy.sparse.csgraph.dijkstra`.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    if obstacles.segment_free(start, goal):
        return math.dist(start, goal)
    nodes, edges, lengths = visibility_graph(obstacles, start, goal, per_circle)
    n = nodes.shape[0]
    graph = coo_matrix((lengths, (edges[:, 0], edges[:, 1])), shape=(n, n)).tocsr()
    dist = dijkstra(graph, directed=False, indices=0)
    return float(dist[1])


# ---------------------------------------------------------------------- evaluation helpers


def _collides(result: PlanResult, obstacles: Obstacles) -> bool:
    for path in (result.path, result.smoothed):
        p = np.asarray(path, dtype=float).reshape(-1, 2)
        if result.escaped:
            if len(p) > 1 and not obstacles.point_free(p[1]):
                return True
            p = p[1:]
        if len(p) > 1 and not np.all(obstacles.path_free(p)):
            return True
    return False


def _optimal_length(result: PlanResult, obstacles: Obstacles, start: Point) -> float:
    """The shortest path from the planner's root (after any escape) to its goal, plus the escape segment."""
    if result.status == "trivial" and not result.escaped:
        return math.dist(start, result.goal)
    root = result.path[1] if result.escaped else result.path[0]
    extra = math.dist(start, root) if result.escaped else 0.0
    return extra + shortest_path_length(obstacles, root, result.goal)


def _ms_stats(times_s: Sequence[float]) -> dict[str, float]:
    t = np.asarray(times_s, dtype=float) * 1e3
    if t.size == 0:
        return {"time_median_ms": math.nan, "time_p99_ms": math.nan, "time_max_ms": math.nan}
    return {
        "time_median_ms": float(np.median(t)),
        "time_p99_ms": float(np.percentile(t, 99)),
        "time_max_ms": float(t.max()),
    }


def _mean(values: Sequence[float]) -> float:
    return float(np.mean(values)) if len(values) else math.nan


PLANNERS: dict[str, Callable[[int], ERRTPlanner]] = {
    "errt": lambda s: ERRTPlanner(seed=s),
    "rrt": lambda s: RRTPlanner(seed=s),
}


def _run_static(suite: Sequence[Scene]) -> tuple[dict[str, Any], dict[str, list[float]], dict[str, Any]]:
    """Plan every scene with both planners: per-class statistics, every plan time, and the length ratios."""
    rows: list[dict[str, Any]] = []
    for sc in suite:
        row: dict[str, Any] = {"kind": sc.kind}
        for name, make in PLANNERS.items():
            res = make(sc.seed).plan(sc.start, sc.goal, sc.obstacles)
            toward = math.dist(res.path[-1], res.goal) < math.dist(sc.start, res.goal) - 1e-9
            collided = _collides(res, sc.obstacles)
            row[name] = {
                "result": res,
                "success": res.reached,
                "trivial": res.status == "trivial",
                "correct_partial": res.status == "partial" and toward and not collided,
                "collided": collided,
            }
        if row["errt"]["success"] and row["rrt"]["success"]:
            opt = _optimal_length(row["errt"]["result"], sc.obstacles, sc.start)
            row["optimal_m"] = opt
            for name in PLANNERS:
                row[name]["ratio"] = path_length(row[name]["result"].smoothed) / opt if opt > 0 else 1.0
        rows.append(row)
    per_class: dict[str, Any] = {}
    times: dict[str, list[float]] = {name: [] for name in PLANNERS}
    for kind in CLASSES:
        sel = [r for r in rows if r["kind"] == kind]
        both = [r for r in sel if "optimal_m" in r]
        stats: dict[str, Any] = {"scenes": len(sel), "both_reached": len(both)}
        for name in PLANNERS:
            res = [r[name]["result"] for r in sel]
            times[name].extend(x.time_s for x in res)
            ratios = [r[name]["ratio"] for r in both]
            nontrivial = [r[name]["ratio"] for r in both if not (r["errt"]["trivial"] and r["rrt"]["trivial"])]
            s = {
                "success": _mean([r[name]["success"] for r in sel]),
                "trivial": _mean([r[name]["trivial"] for r in sel]),
                "collisions": int(sum(r[name]["collided"] for r in sel)),
                "nodes_mean": _mean([x.nodes for x in res]),
                "iterations_mean": _mean([x.iterations for x in res]),
                **_ms_stats([x.time_s for x in res]),
                "length_ratio_mean": _mean(ratios),
                "length_ratio_max": float(max(ratios)) if ratios else math.nan,
                "length_ratio_min": float(min(ratios)) if ratios else math.nan,
                "length_ratio_nontrivial_mean": _mean(nontrivial),
                "nontrivial_both_reached": len(nontrivial),
            }
            if kind == "unreachable":
                s["correct_partial"] = _mean([r[name]["correct_partial"] for r in sel])
            stats[name] = s
        per_class[kind] = stats
    ratios_all = {name: [r[name]["ratio"] for r in rows if "optimal_m" in r] for name in PLANNERS}
    ratios_nt = {
        name: [
            r[name]["ratio"] for r in rows if "optimal_m" in r and not (r["errt"]["trivial"] and r["rrt"]["trivial"])
        ]
        for name in PLANNERS
    }
    summary = {
        "ratios": ratios_all,
        "ratios_nontrivial": ratios_nt,
        "suite": suite,
    }
    return per_class, times, summary


# ---------------------------------------------------------------------- replanning


def _sequence_frames(rng: np.random.Generator, frames: int) -> tuple[list[Obstacles], Point, Point]:
    """Obstacle sets for ``frames`` frames of one sequence, with its start and goal."""
    lo, hi = np.array(B02[:2]), np.array(B02[2:])
    side = float(rng.choice([-1.0, 1.0]))
    start = (side * -1.15, float(rng.uniform(-0.8, 0.8)))
    goal = (side * 1.15, float(rng.uniform(-0.8, 0.8)))
    crowd: list[np.ndarray] = []  # in the middle third, within 0.4 m of the start-goal line: it starts blocked
    for _ in range(9):
        for _ in range(200):
            x = rng.uniform(-0.45, 0.45)
            y_line = start[1] + (goal[1] - start[1]) * (x - start[0]) / (goal[0] - start[0])
            p = np.array([x, float(np.clip(y_line + rng.uniform(-0.4, 0.4), lo[1], hi[1]))])
            if all(math.dist(p, c) >= 2 * ROBOT_RADIUS for c in crowd):
                break
        crowd.append(p)
    pos = np.array(crowd)
    speed = rng.uniform(0.0, MAX_SPEED, 9)
    heading = rng.uniform(0.0, 2 * math.pi, 9)
    vel = np.stack([speed * np.cos(heading), speed * np.sin(heading)], axis=1)
    out = []
    for _ in range(frames):
        out.append(Obstacles.from_circles(pos.copy(), list(RADII_5V5), BOXES02, B02))
        pos = pos + vel * DT
        below, above = pos < lo, pos > hi
        pos = np.where(below, 2 * lo - pos, np.where(above, 2 * hi - pos, pos))
        vel = np.where(below | above, -vel, vel)
    return out, start, goal


def _run_replanning(sequences: int, frames: int, seed: int) -> tuple[dict[str, Any], dict[str, list[float]]]:
    per: dict[str, dict[str, list[float]]] = {
        n: {"nodes": [], "iterations": [], "success": [], "time": [], "trivial": []} for n in PLANNERS
    }
    collisions = {n: 0 for n in PLANNERS}
    for q in range(sequences):
        obs_frames, start0, goal = _sequence_frames(np.random.default_rng((seed, 10_000 + q)), frames)
        planners = {name: make(seed * 1_000_003 + 500_000 + q) for name, make in PLANNERS.items()}
        starts = {name: start0 for name in PLANNERS}
        for obs in obs_frames:
            for name, planner in planners.items():
                s = starts[name]
                res = planner.plan(s, goal, obs)
                rec = per[name]
                rec["nodes"].append(res.nodes)
                rec["iterations"].append(res.iterations)
                rec["success"].append(res.reached)
                rec["trivial"].append(res.status == "trivial")
                rec["time"].append(res.time_s)
                collisions[name] += _collides(res, obs)
                w = res.waypoint
                d = math.dist(s, w)
                f = min(1.0, MAX_SPEED * DT / d) if d > 0 else 0.0
                starts[name] = (s[0] + f * (w[0] - s[0]), s[1] + f * (w[1] - s[1]))
    stats: dict[str, Any] = {"sequences": sequences, "frames": frames, "hz": 60}
    for name, rec in per.items():
        stats[name] = {
            "nodes_mean": _mean(rec["nodes"]),
            "iterations_mean": _mean(rec["iterations"]),
            "success": _mean(rec["success"]),
            "trivial": _mean(rec["trivial"]),
            "collisions": collisions[name],
            **_ms_stats(rec["time"]),
        }
    nodes_e = stats["errt"]["nodes_mean"]
    stats["rrt_over_errt_nodes"] = stats["rrt"]["nodes_mean"] / nodes_e if nodes_e > 0 else math.inf
    return stats, {name: rec["time"] for name, rec in per.items()}


# ---------------------------------------------------------------------- picture


def _recording(obstacles: Obstacles) -> tuple[Obstacles, list[tuple[float, float, float, float]]]:
    """A copy of ``obstacles`` that records every free segment the planner's scalar test accepts.

    Every accepted extension (and the final connection to the goal) becomes a tree edge, so replaying a plan
    with the same seed on this copy yields the tree (the straight start–goal test is recorded too when it
    passes, which is then the whole trivial "tree").
    """
    edges: list[tuple[float, float, float, float]] = []

    class _Rec(Obstacles):
        def _segment_free_xy(self, ax: float, ay: float, bx: float, by: float) -> bool:
            ok = super()._segment_free_xy(ax, ay, bx, by)
            if ok:
                edges.append((ax, ay, bx, by))
            return ok

    rec = _Rec(obstacles.centers, obstacles.radii, obstacles.boxes, obstacles.bounds, obstacles.margin)
    return rec, edges


def _draw(picture: str, examples: dict[str, Scene], seed: int, frames: int) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Rectangle

    kinds = [k for k in CLASSES if k in examples]
    cols = 4
    rows = max(1, math.ceil(len(kinds) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.9 * rows), squeeze=False)
    for ax in axes.flat:
        ax.set_axis_off()
    for ax, kind in zip(axes.flat, kinds):
        sc = examples[kind]
        obs = sc.obstacles
        rec, edges = _recording(obs)
        res = ERRTPlanner(seed=sc.seed).plan(sc.start, sc.goal, rec)
        ax.set_axis_on()
        b = obs.bounds
        assert b is not None
        ax.add_patch(Rectangle((b[0], b[1]), b[2] - b[0], b[3] - b[1], fill=False, ec="k", lw=1.0))
        for c, r in zip(obs.centers, obs.radii):
            ax.add_patch(Circle(tuple(c), r, color="tab:red", alpha=0.35, lw=0))
        for x0, y0, x1, y1 in obs.boxes:
            ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, color="0.5", alpha=0.4, lw=0))
        if res.status != "trivial":
            for ax0, ay0, bx0, by0 in edges:
                ax.plot([ax0, bx0], [ay0, by0], color="tab:blue", lw=0.4, alpha=0.5)
        p = np.asarray(res.path)
        s = np.asarray(res.smoothed)
        ax.plot(p[:, 0], p[:, 1], color="tab:orange", lw=1.0, label="raw")
        ax.plot(s[:, 0], s[:, 1], color="tab:green", lw=2.0, label="smoothed")
        ax.plot(*sc.start, "ko", ms=5)
        ax.plot(*sc.goal, "k*", ms=10)
        ax.set_xlim(b[0] - 0.1, b[2] + 0.1)
        ax.set_ylim(b[1] - 0.1, b[3] + 0.1)
        ax.set_aspect("equal")
        ax.tick_params(labelsize=6)
        ax.set_title(f"{kind}: {res.status}, {res.nodes} nodes", fontsize=9)
    axes.flat[0].legend(fontsize=7, loc="lower left")
    if len(kinds) < axes.size:
        _draw_replanning(axes.flat[len(kinds)], seed, max(frames, 2))
    fig.suptitle(
        "ERRT example scenes: tree (blue), raw path (orange), smoothed path (green); start ●, goal ★", fontsize=10
    )
    fig.tight_layout()
    Path(picture).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(picture, dpi=110)
    plt.close(fig)


def _draw_replanning(ax: Any, seed: int, frames: int) -> None:
    """The first replanning sequence: the obstacles' tracks, the ERRT robot's track and its last plan."""
    from matplotlib.patches import Circle

    obs_frames, start, goal = _sequence_frames(np.random.default_rng((seed, 10_000)), frames)
    planner = ERRTPlanner(seed=seed * 1_000_003 + 500_000)
    track = [start]
    res = None
    for obs in obs_frames:
        s = track[-1]
        res = planner.plan(s, goal, obs)
        w = res.waypoint
        d = math.dist(s, w)
        f = min(1.0, MAX_SPEED * DT / d) if d > 0 else 0.0
        track.append((s[0] + f * (w[0] - s[0]), s[1] + f * (w[1] - s[1])))
    assert res is not None
    last = obs_frames[-1]
    tracks = np.array([o.centers for o in obs_frames])  # (frames, 9, 2)
    ax.set_axis_on()
    b = B02
    ax.plot([b[0], b[2], b[2], b[0], b[0]], [b[1], b[1], b[3], b[3], b[1]], "k-", lw=1.0)
    for k in range(tracks.shape[1]):
        ax.plot(tracks[:, k, 0], tracks[:, k, 1], color="tab:red", lw=0.6, alpha=0.6)
    for c, r in zip(obs_frames[0].centers, obs_frames[0].radii):
        ax.add_patch(Circle(tuple(c), r, fill=False, ec="tab:red", alpha=0.4, lw=0.6, ls="--"))
    for c, r in zip(last.centers, last.radii):
        ax.add_patch(Circle(tuple(c), r, color="tab:red", alpha=0.35, lw=0))
    cache = planner.cache
    if cache is not None:
        ax.plot(cache[:, 0], cache[:, 1], ".", color="tab:purple", ms=2, label="cache")
    t = np.array(track)
    ax.plot(t[:, 0], t[:, 1], "k-", lw=1.5, label="robot")
    sm = np.asarray(res.smoothed)
    ax.plot(sm[:, 0], sm[:, 1], color="tab:green", lw=2.0)
    ax.plot(*start, "ko", ms=5)
    ax.plot(*goal, "k*", ms=10)
    ax.set_xlim(b[0] - 0.1, b[2] + 0.1)
    ax.set_ylim(b[1] - 0.1, b[3] + 0.1)
    ax.set_aspect("equal")
    ax.tick_params(labelsize=6)
    ax.legend(fontsize=7, loc="lower left")
    ax.set_title(f"replanning, {frames} frames: last {res.status}, {res.nodes} nodes", fontsize=9)


# ---------------------------------------------------------------------- the benchmark


def bench_errt(
    scenes: int = 300, sequences: int = 50, frames: int = 60, seed: int = 0, picture: str | None = None
) -> dict[str, Any]:
    """The ERRT benchmark (see the module docstring).

    Args:
        scenes: Static scenes (dealt round-robin into the seven classes).
        sequences: Replanning sequences.
        frames: Frames per sequence (60 Hz).
        seed: Suite seed.
        picture: Write a PNG of one example scene per class here (needs matplotlib).

    Returns:
        The JSON-ready record, with a ``"checks"`` list.
    """
    t0 = time.perf_counter()
    suite = static_suite(scenes, seed)
    per_class, static_times, summary = _run_static(suite)
    replan, replan_times = _run_replanning(sequences, frames, seed)

    checks = []
    for kind in CLASSES:
        st = per_class[kind]
        key = "correct_partial" if kind == "unreachable" else "success"
        checks.append(check(f"ERRT - RRT success, {kind}", st["errt"][key] - st["rrt"][key], "fraction", ">= 0"))
    checks.append(check("replanning RRT nodes / ERRT nodes", replan["rrt_over_errt_nodes"], "ratio", ">= 2.0"))
    ratios = summary["ratios"]["errt"]
    checks.append(
        check(
            "ERRT smoothed length / shortest path (mean, both reached, all classes)",
            _mean(ratios) if ratios else math.inf,
            "ratio",
            "<= 1.15",
        )
    )
    all_errt = static_times["errt"] + replan_times["errt"]
    overall = _ms_stats(all_errt)
    checks.append(check("ERRT plan time p99 (static + replanning)", overall["time_p99_ms"], "ms", "<= 2.0"))
    checks.append(check("ERRT plan time median (static + replanning)", overall["time_median_ms"], "ms", "<= 0.3"))

    if picture is not None:
        _draw(picture, _example_scenes(summary["suite"]), seed, frames)

    def rounded(x: Any) -> Any:
        if isinstance(x, float):
            return None if math.isnan(x) else round(x, 4)
        if isinstance(x, dict):
            return {k: rounded(v) for k, v in x.items()}
        return x

    return {
        "benchmark": "errt",
        "python": platform.python_version(),
        "machine": platform.machine(),
        "seed": seed,
        "scenes": scenes,
        "sequences": sequences,
        "frames": frames,
        "statistic": (
            "static: one fresh planner per scene and type, same seed; replanning: one persistent planner per "
            "sequence and type; times are PlanResult.time_s (plan + smoothing)"
        ),
        "static": rounded(per_class),
        "static_all": rounded(
            {
                name: {
                    **_ms_stats(static_times[name]),
                    "length_ratio_mean": _mean(summary["ratios"][name]),
                    "length_ratio_nontrivial_mean": _mean(summary["ratios_nontrivial"][name]),
                    "both_reached": len(summary["ratios"][name]),
                    "nontrivial_both_reached": len(summary["ratios_nontrivial"][name]),
                }
                for name in PLANNERS
            }
        ),
        "replanning": rounded(replan),
        "errt_time_all": rounded(overall),
        "picture": picture,
        "wall_s": round(time.perf_counter() - t0, 2),
        "checks": checks,
    }


def _example_scenes(suite: Sequence[Scene]) -> dict[str, Scene]:
    """One scene per class for the picture: the first whose ERRT plan was not trivial."""
    out: dict[str, Scene] = {}
    for kind in CLASSES:
        sel = [s for s in suite if s.kind == kind]
        if not sel:
            continue
        pick = next(
            (s for s in sel if ERRTPlanner(seed=s.seed).plan(s.start, s.goal, s.obstacles).status != "trivial"),
            sel[0],
        )
        out[kind] = pick
    return out


def main(argv: Sequence[str] | None = None) -> None:
    """Command line: print the record as JSON."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=int, default=300)
    ap.add_argument("--sequences", type=int, default=50)
    ap.add_argument("--frames", type=int, default=60)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--picture", default=None)
    a = ap.parse_args(argv)
    print(json.dumps(bench_errt(a.scenes, a.sequences, a.frames, a.seed, a.picture), indent=2))


if __name__ == "__main__":
    main()
