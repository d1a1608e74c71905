"""What the opponent model's histograms say (SPEC §15 uses; the paper's section 3.3 list).

Every function reads an :class:`~playbook_agent.opponent_model.model.OpponentModel` (team frame: our goal at
−x, theirs at +x, +y to our left looking up-field) and returns small frozen records with the ``seconds``
(decayed seconds of data) each estimate rests on, so a play can refuse to act on too little:

* :func:`static_positions` — spots robots hold (static-occupancy clusters): send a robot there;
* :func:`lanes`, :func:`busiest_lane_point`, :func:`recurring_paths` — used trajectories: block them;
* :func:`attack_sides` — where they have the ball in our half (left / centre / right): defend there;
* :func:`capabilities`, :func:`team_capability` — max speed and acceleration: prediction and intercepts;
* :func:`robots_to_ball` — how many robots they send to the ball: the number of our defenders;
* :func:`role_structure`, :func:`goalie_estimate` — "goalie + circle r=1.00 + circle r=1.60 + attacker + support";
* :func:`most_occupied_cell` — a tactic target ("their most occupied cell on our half");
* :func:`summarize` — all of it, with :meth:`OpponentSummary.predicates` for the play language.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from playbook_agent.opponent_model.histograms import histogram_quantile
from playbook_agent.opponent_model.model import N_DIRECTIONS, OpponentModel

__all__ = [
    "StaticPosition",
    "Lane",
    "RecurringPath",
    "AttackSides",
    "Capability",
    "BallEngagement",
    "GoalieEstimate",
    "RoleEstimate",
    "RoleStructure",
    "OpponentSummary",
    "static_positions",
    "lanes",
    "busiest_lane_point",
    "recurring_paths",
    "attack_sides",
    "capabilities",
    "team_capability",
    "robots_to_ball",
    "goalie_estimate",
    "role_structure",
    "most_occupied_cell",
    "summarize",
]


# ------------------------------------------------------------------------------------------ static positions


@dataclass(frozen=True)
class StaticPosition:
    """A spot a robot holds.

    Attributes:
        robot_id: The robot.
        x: Centre x (m): the mean of its static samples in the cluster.
        y: Centre y (m).
        seconds: Decayed seconds it stood there (s).
        fraction: ``seconds`` over the robot's observed seconds.
    """

    robot_id: int
    x: float
    y: float
    seconds: float
    fraction: float


def static_positions(
    model: OpponentModel,
    min_fraction: float = 0.3,
    min_seconds: float = 3.0,
    radius: float = 0.15,
    per_robot: int = 3,
) -> list[StaticPosition]:
    """Spots where a robot stands still (below the model's ``static_speed``) for a large share of its time.

    Per robot: the cell with the most static seconds seeds a cluster of the static cells whose mean position
    lies within ``radius`` of the seed's; the cluster counts when it holds at least ``min_fraction`` of the
    robot's observed seconds and ``min_seconds``; its cells are removed and the next seed is tried (up to
    ``per_robot`` spots).

    Returns:
        Spots, most held first.
    """
    out: list[StaticPosition] = []
    for rid in model.robot_ids:
        total = model.observed_seconds(rid)
        if total <= 0:
            continue
        wgt, mx, my = model.static_grid(rid)
        s = model.slot(rid)
        sx = model.static_sx[s] * model.clock.scale
        sy = model.static_sy[s] * model.clock.scale
        wgt = wgt.copy()
        for _ in range(per_robot):
            k = int(np.argmax(wgt))
            ix, iy = np.unravel_index(k, wgt.shape)
            if not wgt[ix, iy] > 0:
                break
            cx, cy = mx[ix, iy], my[ix, iy]
            with np.errstate(invalid="ignore"):
                members = (wgt > 0) & (np.hypot(mx - cx, my - cy) <= radius)
            w = float(wgt[members].sum())
            if w < min_seconds or w < min_fraction * total:
                break
            out.append(StaticPosition(rid, float(sx[members].sum() / w), float(sy[members].sum() / w), w, w / total))
            wgt[members] = 0.0
    out.sort(key=lambda p: -p.seconds)
    return out


# ------------------------------------------------------------------------------------------ lanes and paths


@dataclass(frozen=True)
class Lane:
    """Motion through one cell.

    Attributes:
        x: Cell centre x (m).
        y: Cell centre y (m).
        vx: Mean velocity x of the moving samples (m/s).
        vy: Mean velocity y (m/s).
        direction: Centre of the most used of the 8 direction bins (rad).
        consistency: Share of the moving seconds in that bin.
        axial: Share in that bin and the opposite one (a two-way lane has a low consistency, a high axial).
        seconds: Moving seconds in the cell (s).
    """

    x: float
    y: float
    vx: float
    vy: float
    direction: float
    consistency: float
    axial: float
    seconds: float


def lanes(model: OpponentModel, robot_id: int | None = None, min_seconds: float = 0.5) -> list[Lane]:
    """Cells robots move through (at least ``min_seconds`` moving), busiest first."""
    wgt, vx, vy, dirs = model.lane_grid(robot_id)
    out: list[Lane] = []
    for ix, iy in zip(*np.nonzero(wgt >= min_seconds)):
        d = dirs[ix, iy]
        total = float(wgt[ix, iy])
        k = int(np.argmax(d))
        x, y = model.grid.centre(int(ix), int(iy))
        out.append(
            Lane(
                x,
                y,
                float(vx[ix, iy]),
                float(vy[ix, iy]),
                k * 2 * math.pi / N_DIRECTIONS,
                float(d[k]) / total,
                float(d[k] + d[(k + N_DIRECTIONS // 2) % N_DIRECTIONS]) / total,
                total,
            )
        )
    out.sort(key=lambda lane: -lane.seconds)
    return out


@dataclass(frozen=True)
class RecurringPath:
    """A trip robots make again and again (start → end, the same way).

    Attributes:
        points: The mean trip, ``trip_points`` points (m).
        count: Decayed number of trips in it.
        robot_ids: Robots that made them.
        duration_s: Mean trip duration (s).
        length_m: Length of the mean trip (m).
    """

    points: tuple[tuple[float, float], ...]
    count: float
    robot_ids: tuple[int, ...]
    duration_s: float
    length_m: float


def recurring_paths(model: OpponentModel, match_m: float = 0.15, min_count: float = 3.0) -> list[RecurringPath]:
    """Trips clustered greedily: the heaviest trip not yet in a path seeds one, and every other free trip
    within ``match_m`` root-mean-square point-to-point distance of the seed (same direction) joins it; paths
    of at least ``min_count`` (decayed) trips are returned, most frequent first, with the weighted mean trip.

    Vectorised (one Gram matrix of the flattened trips): about 1 ms for a full ring buffer of 400 trips."""
    trips = [t for t in model.trips() if t[2] > 0]
    if not trips:
        return []
    ids = np.array([t[0] for t in trips])
    pts = np.stack([t[1] for t in trips])  # (n, P, 2)
    w = np.array([t[2] for t in trips])
    dur = np.array([t[3] for t in trips])
    flat = pts.reshape(len(trips), -1)
    sq = (flat**2).sum(axis=1)
    d2 = np.maximum(sq[:, None] + sq[None, :] - 2.0 * flat @ flat.T, 0.0) / pts.shape[1]
    dist = np.sqrt(d2)  # (n, n) root-mean-square point distance
    free = np.ones(len(trips), dtype=bool)
    out: list[RecurringPath] = []
    for seed in np.argsort(-w, kind="stable"):
        if not free[seed]:
            continue
        members = free & (dist[seed] <= match_m)
        free &= ~members
        wm = w[members]
        count = float(wm.sum())
        if count < min_count:
            continue
        mean = (pts[members] * wm[:, None, None]).sum(axis=0) / count
        length = float(np.hypot(*np.diff(mean, axis=0).T).sum())
        out.append(
            RecurringPath(
                tuple((float(x), float(y)) for x, y in mean),
                count,
                tuple(sorted({int(r) for r in ids[members]})),
                float((dur[members] * wm).sum() / count),
                length,
            )
        )
    out.sort(key=lambda p: -p.count)
    return out


def _region_mask(model: OpponentModel, region: str | tuple[float, float, float, float]) -> np.ndarray:
    xs, ys = model.grid.centres()
    if region == "our_half":
        return xs < 0
    if region == "their_half":
        return xs > 0
    if region == "field":
        return np.ones_like(xs, dtype=bool)
    if isinstance(region, tuple) and len(region) == 4:
        x0, x1, y0, y1 = region
        return (xs >= x0) & (xs <= x1) & (ys >= y0) & (ys <= y1)
    raise ValueError(f"region: expected 'our_half', 'their_half', 'field' or (x0, x1, y0, y1), got {region!r}")


def busiest_lane_point(
    model: OpponentModel, region: str | tuple[float, float, float, float] = "our_half", min_seconds: float = 1.0
) -> tuple[float, float, float] | None:
    """(x, y, direction (rad)) of the cell in ``region`` the opponents move through most (a point to block),
    or None with less than ``min_seconds`` of motion there."""
    wgt, _, _, dirs = model.lane_grid()
    wgt = np.where(_region_mask(model, region), wgt, 0.0)
    k = int(np.argmax(wgt))
    ix, iy = np.unravel_index(k, wgt.shape)
    if wgt[ix, iy] < min_seconds:
        return None
    x, y = model.grid.centre(int(ix), int(iy))
    return x, y, int(np.argmax(dirs[ix, iy])) * 2 * math.pi / N_DIRECTIONS


def most_occupied_cell(
    model: OpponentModel,
    region: str | tuple[float, float, float, float] = "our_half",
    robot_id: int | None = None,
    min_seconds: float = 1.0,
) -> tuple[float, float, float] | None:
    """(x, y (cell centre, m), seconds) of the opponents' most occupied cell in ``region`` ("our_half",
    "their_half", "field" or (x0, x1, y0, y1)), or None with less than ``min_seconds`` there — a tactic
    target such as "the opponent's most occupied cell on our half"."""
    occ = np.where(_region_mask(model, region), model.occupancy_grid(robot_id), 0.0)
    k = int(np.argmax(occ))
    ix, iy = np.unravel_index(k, occ.shape)
    if occ[ix, iy] < min_seconds:
        return None
    x, y = model.grid.centre(int(ix), int(iy))
    return x, y, float(occ[ix, iy])


# ------------------------------------------------------------------------------------------ attacks


@dataclass(frozen=True)
class AttackSides:
    """Where the ball is while they are at it first (their nearest robot within 0.3 m of it and nearer than
    ours; our team frame: left = +y, looking from our goal up-field).

    Attributes:
        left: Share with y > ``band`` × half-width.
        centre: Share in between.
        right: Share with y < −``band`` × half-width.
        mean_y: Mean ball y (m).
        seconds: Decayed seconds of their ball in ``region`` (s).
        region: ``"our_half"``, or ``"field"`` when our half had less than ``min_seconds``.
    """

    left: float
    centre: float
    right: float
    mean_y: float
    seconds: float
    region: str

    @property
    def side(self) -> str:
        """The largest share's name (``"left"``, ``"centre"`` or ``"right"``; ``"unknown"`` without data)."""
        if not self.seconds > 0:
            return "unknown"
        shares = {"left": self.left, "centre": self.centre, "right": self.right}
        return max(shares, key=shares.get)


def attack_sides(model: OpponentModel, band: float = 1 / 3, min_seconds: float = 1.0) -> AttackSides:
    """Left / centre / right shares of their ball (see :class:`AttackSides`) in our half (x < 0), or on the
    whole field when our half has less than ``min_seconds`` of it. Measured against ``left-attack`` (6 seeds ×
    120 s, ``scripted`` observer): 52–88 % on its side, where the SPEC possession gave the wrong side once."""
    grid = model.grid
    ball = model.their_ball * model.clock.scale
    xs, ys = grid.centres()
    region = "our_half"
    w = np.where(xs < 0, ball, 0.0)
    if w.sum() < min_seconds:
        w, region = ball, "field"
    total = float(w.sum())
    if not total > 0:
        return AttackSides(0.0, 0.0, 0.0, math.nan, 0.0, region)
    edge = band * model.field.half_width
    left = float(w[ys > edge].sum()) / total
    right = float(w[ys < -edge].sum()) / total
    centre = float(w[np.abs(ys) <= edge].sum()) / total
    return AttackSides(left, centre, right, float((w * ys).sum()) / total, total, region)


# ------------------------------------------------------------------------------------------ capabilities


@dataclass(frozen=True)
class Capability:
    """Estimated dynamics of one robot (or the team).

    Attributes:
        robot_id: The robot, None for the team.
        max_speed: High quantile of the speed among moving samples (m/s), NaN without data.
        max_accel: High quantile of the acceleration among accelerating samples (m/s²), NaN without data.
        mean_speed: Mean speed over all samples (m/s).
        speed_seconds: Moving seconds behind ``max_speed`` (s).
        accel_seconds: Accelerating seconds behind ``max_accel`` (s).
    """

    robot_id: int | None
    max_speed: float
    max_accel: float
    mean_speed: float
    speed_seconds: float
    accel_seconds: float


def _capability(
    model: OpponentModel,
    rid: int | None,
    speed_quantile: float,
    accel_quantile: float,
    speed_floor: float,
    accel_floor: float,
) -> Capability:
    se, sh = model.speed_histogram(rid, fine=True)
    ae, ah = model.accel_histogram(rid, fine=True)
    total = float(sh.sum())
    mean = float((sh * (se[:-1] + se[1:]) / 2).sum() / total) if total > 0 else math.nan

    def above(edges: np.ndarray, h: np.ndarray, floor: float) -> float:
        k = int(np.searchsorted(edges, floor, side="right")) - 1
        part = h[k] * (edges[k + 1] - floor) / (edges[k + 1] - edges[k]) if 0 <= k < len(h) else 0.0
        return float(h[k + 1 :].sum() + part)

    return Capability(
        rid,
        histogram_quantile(sh, se, speed_quantile, speed_floor),
        histogram_quantile(ah, ae, accel_quantile, accel_floor),
        mean,
        above(se, sh, speed_floor),
        above(ae, ah, accel_floor),
    )


def capabilities(
    model: OpponentModel,
    speed_quantile: float = 0.98,
    accel_quantile: float = 0.9,
    speed_floor: float = 0.2,
    accel_floor: float = 0.5,
) -> dict[int, Capability]:
    """Max speed and acceleration per robot.

    The maximum is a high quantile of the decayed histogram restricted to samples above a floor (moving
    faster than ``speed_floor`` m/s, accelerating harder than ``accel_floor`` m/s²), so time standing still
    does not dilute it and single-frame noise spikes do not set it: the 98th percentile of the moving speeds,
    the 90th of the accelerations (their estimate jitters more, see the model's docstring). Measured with the
    ``cmdragons2002`` vision noise on shuttling robots capped at 1.0–1.7 m/s and 1.5–3 m/s² (60 s): speeds
    −1.5…+1.8 %, accelerations −1.7…+7.6 %.
    """
    return {
        rid: _capability(model, rid, speed_quantile, accel_quantile, speed_floor, accel_floor)
        for rid in model.robot_ids
    }


def team_capability(model: OpponentModel, min_seconds: float = 2.0, **kwargs: float) -> Capability:
    """The team's fastest robot's figures (each the maximum over robots with at least ``min_seconds`` of data
    behind it); NaN without any."""
    caps = capabilities(model, **kwargs).values()
    speeds = [c.max_speed for c in caps if c.speed_seconds >= min_seconds and math.isfinite(c.max_speed)]
    accels = [c.max_accel for c in caps if c.accel_seconds >= min_seconds and math.isfinite(c.max_accel)]
    means = [c.mean_speed for c in caps if math.isfinite(c.mean_speed)]
    return Capability(
        None,
        max(speeds) if speeds else math.nan,
        max(accels) if accels else math.nan,
        float(np.mean(means)) if means else math.nan,
        float(sum(c.speed_seconds for c in caps)),
        float(sum(c.accel_seconds for c in caps)),
    )


# ------------------------------------------------------------------------------------------ the ball


@dataclass(frozen=True)
class BallEngagement:
    """How many robots they send to the ball.

    The SPEC's "robots near the ball (within 0.3 m)" is a per-frame count, but a robot sent to the ball is
    not always within 0.3 m of it: the ball is kicked away, the robot goes round it to line up, the other team
    contests it (measured against ``swarm``, whose three ball robots aim at 0.2 m: two of them within 0.3 m
    most of the time, three only 9 %). So the estimate is per robot: a robot is *sent to the ball* when it
    follows it: the mean of two shares is at least ``score`` (0.45) — its *follow share*, the share of the
    ball-seen time within the model's ``follow_ball_m`` (0.5 m) of the ball, and its *tracking* τ = 1 −
    E|r − b|² / E|r̄ − b|² (robot r, ball b, r̄ the robot's mean position: 0 for a robot that stays put, 1 for
    one glued to the ball). The second keeps out defenders the ball keeps coming to (a circle defender in the
    ball's way spends up to a third of its time within 0.5 m of it). Measured over 6 seeds × 120 s against
    ``swarm``, ``circle-defenders``, ``static-wall`` and ``left-attack``: score 0.48–0.85 for every ball robot,
    at most 0.42 for every other robot (the swarm's defender and the left-attack's wing support come closest).

    Attributes:
        sent: The number of robots sent to the ball (the estimate).
        sent_ids: Their ids.
        follow_share: Per robot, share of its ball-seen time within ``follow_ball_m`` of the ball.
        tracking: Per robot, τ (see above).
        near_share_robot: Per robot, share within ``near_ball_m`` (0.3 m).
        typical_near: Median number within 0.3 m over the time at least one is.
        mean_near: Mean of that count over the same time.
        typical_engaged: Median number engaged (within 0.3 m, or within 1 m and closing at ≥ 0.3 m/s) over
            the time at least one is.
        near_share: Share of the ball-seen time with 0, 1, 2, … of them within 0.3 m.
        seconds: Decayed seconds with the ball seen (s).
    """

    sent: int
    sent_ids: tuple[int, ...]
    follow_share: dict[int, float]
    tracking: dict[int, float]
    near_share_robot: dict[int, float]
    typical_near: int
    mean_near: float
    typical_engaged: int
    near_share: tuple[float, ...]
    seconds: float

    @property
    def typical(self) -> int:
        """Alias of :attr:`sent`."""
        return self.sent


def _median_count(hist: np.ndarray) -> tuple[int, float, float]:
    """(median, mean, weight) of a count histogram over counts ≥ 1."""
    h = hist[1:]
    total = float(h.sum())
    if not total > 0:
        return 0, 0.0, 0.0
    c = np.cumsum(h)
    median = int(np.searchsorted(c, 0.5 * total, side="left")) + 1
    mean = float((h * np.arange(1, len(h) + 1)).sum() / total)
    return median, mean, total


def robots_to_ball(model: OpponentModel, score: float = 0.45, min_seconds: float = 5.0) -> BallEngagement:
    """The number of robots they send to the ball (see :class:`BallEngagement`); robots with less than
    ``min_seconds`` of ball-seen data are not counted."""
    k = model.clock.scale
    near = model.near_count * k
    typical, mean, _ = _median_count(near)
    engaged, _, _ = _median_count(model.engaged_count * k)
    total = float(near.sum())
    dist = tuple(float(v) / total for v in near) if total > 0 else tuple(0.0 for _ in near)
    follow: dict[int, float] = {}
    close: dict[int, float] = {}
    taus: dict[int, float] = {}
    sent: list[int] = []
    for rid in model.robot_ids:
        s = model.slot(rid)
        seen = float(model.ball_slot_seconds[s])
        follow[rid] = float(model.follow_seconds[s] / seen) if seen > 0 else 0.0
        close[rid] = float(model.near_seconds[s] / seen) if seen > 0 else 0.0
        taus[rid] = _tracking(model.ball_pair[s], seen)
        if seen * k >= min_seconds and (follow[rid] + taus[rid]) / 2 >= score:
            sent.append(rid)
    return BallEngagement(len(sent), tuple(sent), follow, taus, close, typical, mean, engaged, dist, total)


def _tracking(pair: np.ndarray, weight: float) -> float:
    """τ = 1 − E|r − b|² / E|r̄ − b|² from the sums of :attr:`OpponentModel.ball_pair` (0 without data)."""
    if not weight > 0:
        return 0.0
    rx, ry, rr, bx, by, bb, rb = pair / weight
    d2 = rr - 2.0 * rb + bb
    dbar2 = bb - 2.0 * (rx * bx + ry * by) + rx * rx + ry * ry
    return float(1.0 - d2 / dbar2) if dbar2 > 1e-9 else 0.0


# ------------------------------------------------------------------------------------------ roles


@dataclass(frozen=True)
class GoalieEstimate:
    """Their goalie.

    Attributes:
        robot_id: The robot most often the goalie, None without data.
        mean_y: Its mean y (m).
        gain: Slope of its y on the ball's y (0: stays central, ~ goal_width / field width: follows the ball).
        offset: Intercept of that fit (m).
        y_edges: Bin edges of the y histogram (m).
        y_seconds: Seconds per bin (s).
        seconds: Decayed seconds with a goalie (s).
    """

    robot_id: int | None
    mean_y: float
    gain: float
    offset: float
    y_edges: tuple[float, ...]
    y_seconds: tuple[float, ...]
    seconds: float


def goalie_estimate(model: OpponentModel) -> GoalieEstimate:
    """Who their goalie is and how it follows the ball (a least-squares fit of its y on the ball's y)."""
    k = model.clock.scale
    g = model.goalie_seconds * k
    ids = model.robot_ids
    hist = model.goalie_y_hist * k
    edges = tuple(float(e) for e in model.goalie_y_edges)
    total = float(g.sum())
    if not total > 0 or not ids:
        return GoalieEstimate(None, math.nan, math.nan, math.nan, edges, tuple(float(v) for v in hist), 0.0)
    rid = max(ids, key=lambda r: g[model.slot(r)])
    sw, sb, sg, sbb, sbg, _ = model.goalie_fit * k
    gain = offset = math.nan
    if sw > 0:
        var = sbb / sw - (sb / sw) ** 2
        if var > 1e-6:
            gain = (sbg / sw - sb / sw * sg / sw) / var
            offset = sg / sw - gain * sb / sw
    centres = (np.asarray(edges[:-1]) + np.asarray(edges[1:])) / 2
    mean_y = float((hist * centres).sum() / hist.sum()) if hist.sum() > 0 else math.nan
    return GoalieEstimate(rid, mean_y, float(gain), float(offset), edges, tuple(float(v) for v in hist), total)


@dataclass(frozen=True)
class RoleEstimate:
    """One robot's role as the histograms show it.

    Attributes:
        robot_id: The robot.
        role: ``"goalie"``, ``"static"`` (holds a spot), ``"circle"`` (keeps a steady distance from their goal
            centre while its bearing changes), ``"attacker"`` (often near the ball) or ``"support"``.
        radius: The circle radius about their goal centre (m), for ``"circle"``.
        centre: The spot (m), for ``"static"``.
        evidence: The share of the robot's time behind the role (goalie time, time on the spot, time within
            the radius band, time within 0.5 m of the ball; 1 − the largest of the last two for a support).
        seconds: The robot's observed seconds (s).
        bearings: For ``"circle"``, the range of its bearing from their goal centre (rad; 0 points from their
            goal straight down the field, > 0 toward +y): the 2nd and 98th weighted percentiles of its
            occupancy cells within 0.15 m of the circle — how far round the goal it goes. None otherwise.
    """

    robot_id: int
    role: str
    radius: float | None
    centre: tuple[float, float] | None
    evidence: float
    seconds: float
    bearings: tuple[float, float] | None = None


@dataclass(frozen=True)
class RoleStructure:
    """The team's role structure.

    Attributes:
        roles: Per robot (goalie first, then circles by radius, statics, attackers, supports).
        circle_radii: Radii of the circle defenders, ascending (m).
        goalie_id: The goalie's id, or None.
        summary: E.g. ``"goalie + circle r=1.00 + circle r=1.60 + attacker + support"``.
    """

    roles: tuple[RoleEstimate, ...]
    circle_radii: tuple[float, ...]
    goalie_id: int | None
    summary: str


def _steady_distance(edges: np.ndarray, h: np.ndarray, band: float) -> tuple[float, float]:
    """(refined mode, share within ±band of it) of a distance histogram."""
    total = float(h.sum())
    if not total > 0:
        return math.nan, 0.0
    width = edges[1] - edges[0]
    k = max(1, int(round(band / width)))
    smooth = np.convolve(h, np.ones(2 * k + 1), mode="same")
    m = int(np.argmax(smooth))
    lo, hi = max(0, m - k), min(len(h), m + k + 1)
    centres = (edges[:-1] + edges[1:]) / 2
    w = h[lo:hi]
    if not w.sum() > 0:
        return math.nan, 0.0
    mode = float((w * centres[lo:hi]).sum() / w.sum())
    inside = (centres >= mode - band) & (centres <= mode + band)
    return mode, float(h[inside].sum()) / total


def _circle_bearings(
    model: OpponentModel, robot_id: int, radius: float, band: float = 0.15
) -> tuple[float, float] | None:
    """The 2nd–98th weighted percentile range of the bearings (from their goal centre) of a robot's occupancy
    cells within ``band`` of the circle of ``radius`` (rad), or None when it has no such cells."""
    cx, cy = model.grid.centres()
    gx = model.field.half_length
    w = model.occupancy_grid(robot_id)
    on = (np.abs(np.hypot(gx - cx, cy) - radius) <= band) & (w > 0)
    if not on.any():
        return None
    phi = np.arctan2(cy[on], gx - cx[on])
    wt = w[on]
    order = np.argsort(phi)
    phi, cum = phi[order], np.cumsum(wt[order]) / wt.sum()
    lo = float(phi[min(int(np.searchsorted(cum, 0.02)), len(phi) - 1)])
    hi = float(phi[min(int(np.searchsorted(cum, 0.98)), len(phi) - 1)])
    return lo, hi


def role_structure(
    model: OpponentModel,
    min_seconds: float = 5.0,
    band_m: float = 0.06,
    circle_share: float = 0.6,
    min_bearing_std: float = 0.1,
    static_share: float = 0.6,
    goalie_share: float = 0.5,
) -> RoleStructure:
    """Classify each robot with at least ``min_seconds`` of data, in this order:

    1. **goalie**: the robot most often the goalie, if it was for ``goalie_share`` of its time;
    2. **static**: a static position (:func:`static_positions`) holding ``static_share`` of its time. Measured
       (2026-12-14, against ``scripted``): the ``static-wall`` robots hold their spots 74–94 % of a 90 s game,
       the ``circle-defenders`` circle robots up to 50 % of a 120 s game (waiting at one bearing while the
       ball stays on one side), hence 0.6 (it was 0.5, which took a circle defender at 50.2 % for static);
    3. **circle**: ``circle_share`` of its time within ±``band_m`` of its modal distance from their goal
       centre, while its bearing from the goal varies (standard deviation ≥ ``min_bearing_std`` rad). The
       radius is the mean distance within the band around the mode of the 1 cm distance histogram
       (smoothed over the band), so restarts, pushes and the odd chase do not move it;
    4. **attacker**: sent to the ball (:func:`robots_to_ball`);
    5. **support**: the rest.
    """
    k = model.clock.scale
    goalie = goalie_estimate(model)
    statics = {p.robot_id: p for p in static_positions(model, min_fraction=static_share, per_robot=1)}
    ball = robots_to_ball(model)
    follow = ball.follow_share
    roles: list[RoleEstimate] = []
    goalie_id = None
    for rid in model.robot_ids:
        seconds = model.observed_seconds(rid)
        if seconds < min_seconds:
            continue
        s = model.slot(rid)
        g_share = float(model.goalie_seconds[s] * k / seconds)
        if rid == goalie.robot_id and g_share >= goalie_share:
            roles.append(RoleEstimate(rid, "goalie", None, None, g_share, seconds))
            goalie_id = rid
            continue
        if rid in statics:
            p = statics[rid]
            roles.append(RoleEstimate(rid, "static", None, (p.x, p.y), p.fraction, seconds))
            continue
        edges, h = model.distance_histogram(rid)
        radius, share = _steady_distance(edges, h, band_m)
        bw, bs, bss = model.bearing[s]
        bearing_std = math.sqrt(max(bss / bw - (bs / bw) ** 2, 0.0)) if bw > 0 else 0.0
        if share >= circle_share and bearing_std >= min_bearing_std:
            bearings = _circle_bearings(model, rid, radius)
            roles.append(RoleEstimate(rid, "circle", radius, None, share, seconds, bearings))
            continue
        if rid in ball.sent_ids:
            roles.append(RoleEstimate(rid, "attacker", None, None, follow[rid], seconds))
            continue
        roles.append(RoleEstimate(rid, "support", None, None, 1.0 - max(share, follow.get(rid, 0.0)), seconds))
    order = {"goalie": 0, "circle": 1, "static": 2, "attacker": 3, "support": 4}
    roles.sort(key=lambda r: (order[r.role], r.radius or 0.0, r.robot_id))
    radii = tuple(r.radius for r in roles if r.role == "circle" and r.radius is not None)
    parts = [f"circle r={r.radius:.2f}" if r.role == "circle" else r.role for r in roles]
    return RoleStructure(tuple(roles), radii, goalie_id, " + ".join(parts) if parts else "unknown")


# ------------------------------------------------------------------------------------------ everything


@dataclass(frozen=True)
class OpponentSummary:
    """Every estimate of a model, with its confidence.

    Attributes:
        name: The opponent's name.
        observed_seconds: Decayed seconds of frames (s).
        roles: :func:`role_structure`.
        statics: :func:`static_positions`.
        paths: :func:`recurring_paths`.
        attacks: :func:`attack_sides`.
        team: :func:`team_capability`.
        robots: :func:`capabilities`.
        ball: :func:`robots_to_ball`.
        goalie: :func:`goalie_estimate`.
        occupied_our_half: :func:`most_occupied_cell` on our half, or None.
        lane_our_half: :func:`busiest_lane_point` on our half, or None.
        min_seconds: The confidence the predicates ask for (s).
    """

    name: str
    observed_seconds: float
    roles: RoleStructure
    statics: tuple[StaticPosition, ...]
    paths: tuple[RecurringPath, ...]
    attacks: AttackSides
    team: Capability
    robots: dict[int, Capability]
    ball: BallEngagement
    goalie: GoalieEstimate
    occupied_our_half: tuple[float, float, float] | None
    lane_our_half: tuple[float, float, float] | None
    min_seconds: float = 20.0
    extra: dict = field(default_factory=dict)

    def predicates(self) -> dict[str, bool]:
        """Booleans a play could test, all False until the model has ``min_seconds`` of data:

        ``opp_model_ready``, ``opp_static_positions`` (a field robot holds a spot for half its time),
        ``opp_circle_defense`` (a circle defender), ``opp_attacks_left`` / ``_centre`` / ``_right`` (at least
        half of their possession in our half there), ``opp_swarms_ball`` (2 or more sent to the ball),
        ``opp_single_chaser`` (1), ``opp_fast`` (a robot above 1.8 m/s), ``opp_central_goalie`` (the goalie
        follows the ball y with a gain below 0.1).
        """
        ready = self.observed_seconds >= self.min_seconds
        a = self.attacks
        roles = {r.role for r in self.roles.roles}
        return {
            "opp_model_ready": ready,
            "opp_static_positions": ready and "static" in roles,
            "opp_circle_defense": ready and "circle" in roles,
            "opp_attacks_left": ready and a.seconds >= 1.0 and a.left >= 0.5,
            "opp_attacks_centre": ready and a.seconds >= 1.0 and a.centre >= 0.5,
            "opp_attacks_right": ready and a.seconds >= 1.0 and a.right >= 0.5,
            "opp_swarms_ball": ready and self.ball.sent >= 2,
            "opp_single_chaser": ready and self.ball.sent == 1,
            "opp_fast": ready and math.isfinite(self.team.max_speed) and self.team.max_speed > 1.8,
            "opp_central_goalie": ready and math.isfinite(self.goalie.gain) and abs(self.goalie.gain) < 0.1,
        }

    def to_dict(self) -> dict:
        """JSON-ready (NaN kept as float NaN; histograms left out)."""
        d = asdict(self)
        d["goalie"].pop("y_edges")
        d["goalie"].pop("y_seconds")
        d["robots"] = {str(k): v for k, v in d["robots"].items()}
        for key in ("follow_share", "tracking", "near_share_robot"):
            d["ball"][key] = {str(k): v for k, v in d["ball"][key].items()}
        d["predicates"] = self.predicates()
        return d


def summarize(model: OpponentModel, min_seconds: float = 20.0) -> OpponentSummary:
    """All the estimates of ``model``."""
    return OpponentSummary(
        model.name,
        model.observed_seconds(),
        role_structure(model),
        tuple(static_positions(model)),
        tuple(recurring_paths(model)),
        attack_sides(model),
        team_capability(model),
        capabilities(model),
        robots_to_ball(model),
        goalie_estimate(model),
        most_occupied_cell(model, "our_half"),
        busiest_lane_point(model, "our_half"),
        min_seconds,
    )
