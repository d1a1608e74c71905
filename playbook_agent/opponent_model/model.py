"""The opponent model (SPEC §15, the paper's section 3.3): histograms of the opponents, collected online.

:class:`OpponentModel` takes one team-frame :class:`~playbook_agent.world.WorldModel` per frame
(:meth:`~OpponentModel.update`) and accumulates, per opponent robot (the team's figure is the sum over its
robots):

* **speed** and **acceleration** histograms (50 bins up to 5 m/s and up to 10 m/s²);
* **occupancy**: seconds spent in each 0.1 m cell of the floor (any field preset);
* **lanes of movement**: per cell, the summed velocity and an 8-direction histogram of the moving samples;
* **static occupancy**: the seconds and summed positions of the samples below 0.15 m/s, per cell;
* **recurring paths**: trips (moving stretches between stops) resampled to 10 points, in a ring buffer;
* **distance and bearing from their goal centre** (1 cm distance bins), for circle defenders;
* **near the ball**: per robot, seconds within 0.3 m and within 0.5 m of the ball (and seconds with the ball
  seen); per frame, a histogram of how many are within 0.3 m (and of how many are "engaged": within 0.3 m
  or closing on the ball, see below);
* **possession** (the playbook's :class:`~playbook_agent.evaluation.PossessionTracker`): seconds theirs / ours /
  loose; and where the ball is while they are *at it first* (their nearest robot within ``near_ball_m`` and
  nearer than ours: a grid — the SPEC possession, 0.3 s alone at the ball, is rare in contested play and
  left too few samples to tell an attack side in a two-minute game);
* **goalie**: which robot it is (the referee's id when given, else the robot in their defense area nearest
  their goal centre), a histogram of its y, and the sums of a linear fit of its y on the ball's y.

Units: every weight is **seconds of observation** (a frame adds its ``dt``), forgotten with a configurable
half-life (:class:`~playbook_agent.opponent_model.histograms.DecayClock`: stored values are scaled, nothing
is touched per frame beyond the bins hit). So any count the model reports is its own confidence: "how many
(decayed) seconds of data say this".

Estimators (documented choices):

* Velocities are the tracker's filtered ones (Kalman filter, team frame). Speed, acceleration and lane samples
  are taken only from robots that are *fresh* (``visible`` and detected within ``max_age_s``) and have been
  continuously fresh for ``settle_s`` (a new or restarted track's velocity is still converging). A robot
  missing from the world model, not fresh, or jumping farther than it could move (a placed robot, a track
  that restarted) breaks its continuity: nothing is ever differenced across a gap.
* Speed (for the speed histogram) is the speed of the mean tracked velocity over the last
  ``speed_window_s`` (0.2 s): the 30 Hz Kalman velocity of a noisy track jitters by a few cm/s and
  overshoots at the end of a ramp, which put the 98th percentile 8 % above a 1 m/s cap; the 0.2 s mean
  brings it within 2 %. Lanes and static samples use the instantaneous tracked speed.
* Acceleration is the magnitude of the least-squares slope of the tracked velocity over the last
  ``accel_window_s`` (0.3 s, about 18 frames at 60 Hz; running sums, O(1) per frame), taken only when the
  window spans no gap. Shorter windows put the velocity jitter into the acceleration, longer ones miss short
  pushes: on the 2002 preset's noise, the 90th percentile of a shuttle's accelerations (caps 1.5–3 m/s²) is
  +6…32 % off with a 0.15 s window, +2…19 % with 0.2 s, −2…+8 % with 0.3 s, −5…+4 % with 0.4 s.
* Position cells clip to the grid's edge cells; speeds and accelerations above the top bin go into it.
* Engaged with the ball: within ``near_ball_m``, or within ``engage_radius_m`` and closing on the ball at
  ``closing_speed`` or more (radial velocity toward it, m/s).

Robot ids: opponents get slots on first sight, up to ``capacity`` (default the field's team size + 3, at most
16); more ids than that are counted in :attr:`OpponentModel.ignored_ids` and otherwise ignored. Duplicate ids
in one world model count once, non-finite states not at all.

Saved per opponent as ``<directory>/<name>.npz`` (:meth:`OpponentModel.save`, :meth:`OpponentModel.load`).

Measured (:func:`bench_update`, CPython 3.11 on one shared core of the development machine): 0.062 ms median,
0.08 ms 95th percentile per frame with 5 opponents on the 2002 field; 0.13 ms with 11 on division A.
"""

from __future__ import annotations

import json
import math
import re
import time
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np

from playbook_agent.evaluation.possession import Possession, PossessionTracker
from playbook_agent.opponent_model.histograms import DecayClock, FieldGrid
from playbook_agent.world import WorldModel
from sslenv.field import FieldGeometry, get_field

__all__ = ["OpponentModelConfig", "OpponentModel", "bench_update", "N_DIRECTIONS", "POSSESSION_ORDER"]

N_DIRECTIONS = 8
"""Direction bins of the lane histograms (45° each, bin 0 centred on +x, counter-clockwise)."""

POSSESSION_ORDER = ("theirs", "ours", "loose")
"""Order of :attr:`OpponentModel.possession_seconds`."""

_FORMAT = 1


@dataclass(frozen=True)
class OpponentModelConfig:
    """Parameters of the opponent model (SPEC §15 defaults).

    Attributes:
        half_life_s: Half-life of the evidence (s); None never forgets.
        cell_m: Occupancy cell side (m).
        speed_bins: Speed histogram bins (the reported histogram; the model keeps ``fine`` times as many
            internally, which the estimates use — a quantile interpolated within a 0.1 m/s bin is off by up to
            half a bin when the data sit at one speed).
        speed_max: Top of the speed histogram (m/s).
        accel_bins: Acceleration histogram bins (likewise).
        fine: Internal bins per reported bin.
        accel_max: Top of the acceleration histogram (m/s²).
        accel_window_s: Length of the velocity regression window for the acceleration (s).
        speed_window_s: The speed histogram takes the speed of the mean tracked velocity over this (s;
            at most ``accel_window_s``).
        max_age_s: A robot is fresh when visible and detected within this (s).
        settle_s: A (re)appearing robot's velocity counts after this long continuously fresh (s).
        max_frame_dt_s: Longer steps between world models count as this long (s); time running backwards
            starts a new episode (continuity broken, data kept).
        max_jump_m: A position change beyond ``speed_max × dt`` plus this breaks the robot's continuity (m).
        static_speed: Samples slower than this are static (m/s).
        lane_speed: Samples at least this fast count in the lanes (m/s).
        near_ball_m: Robot centre within this of the ball's counts as near it (m).
        follow_ball_m: ... within this, as following the ball (the robots sent to the ball spend most of
            their time there) (m).
        engage_radius_m: ... and within this while closing on it counts as engaged (m).
        closing_speed: ... at this radial speed or more (m/s).
        distance_bin_m: Bin of the distance-from-their-goal histograms (m).
        trip_start_speed: A trip starts when the speed rises above this (m/s).
        trip_stop_speed: ... and ends when it falls below this (m/s), or continuity breaks.
        trip_sample_s: Trip points are sampled this often (s).
        trip_points: Points a stored trip is resampled to.
        trip_min_length_m: Shorter trips are not stored (m).
        trip_max_samples: A trip is closed after this many samples.
        max_trips: Trips kept (ring buffer).
        capacity: Opponent slots; 0 = the field's team size + 3 (at most 16).
        position_log: Raw positions kept for position plots (ring buffer of (x, y, slot) rows).
        position_log_period_s: Every this long, each fresh robot's position goes into the log (s).
    """

    half_life_s: float | None = 120.0
    cell_m: float = 0.1
    speed_bins: int = 50
    speed_max: float = 5.0
    accel_bins: int = 50
    fine: int = 10
    accel_max: float = 10.0
    accel_window_s: float = 0.3
    speed_window_s: float = 0.2
    max_age_s: float = 0.1
    settle_s: float = 0.3
    max_frame_dt_s: float = 0.1
    max_jump_m: float = 0.15
    static_speed: float = 0.15
    lane_speed: float = 0.2
    near_ball_m: float = 0.3
    follow_ball_m: float = 0.5
    engage_radius_m: float = 1.0
    closing_speed: float = 0.3
    distance_bin_m: float = 0.01
    trip_start_speed: float = 0.3
    trip_stop_speed: float = 0.15
    trip_sample_s: float = 0.05
    trip_points: int = 10
    trip_min_length_m: float = 0.3
    trip_max_samples: int = 160
    max_trips: int = 400
    capacity: int = 0
    position_log: int = 6000
    position_log_period_s: float = 0.2

    def __post_init__(self) -> None:
        if self.half_life_s is not None and not (self.half_life_s > 0):
            raise ValueError(f"half_life_s must be > 0 s or None, got {self.half_life_s!r}")
        for name in ("cell_m", "speed_max", "accel_max", "accel_window_s", "near_ball_m", "distance_bin_m"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be finite and > 0, got {v!r}")
        if not (isinstance(self.fine, int) and self.fine >= 1):
            raise ValueError(f"fine must be an int >= 1, got {self.fine!r}")
        for name in ("speed_bins", "accel_bins", "trip_points", "trip_max_samples", "max_trips", "position_log"):
            v = getattr(self, name)
            if not (isinstance(v, int) and v >= 2):
                raise ValueError(f"{name} must be an int >= 2, got {v!r}")
        if not (0 < self.speed_window_s <= self.accel_window_s):
            raise ValueError(f"speed_window_s must be in (0, accel_window_s], got {self.speed_window_s!r}")
        if not (isinstance(self.capacity, int) and 0 <= self.capacity <= 64):
            raise ValueError(f"capacity must be an int in 0..64, got {self.capacity!r}")

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> OpponentModelConfig:
        """From :meth:`to_dict` (unknown keys ignored)."""
        known = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in data.items() if k in known})


# arrays that are the model's data (saved, decayed); name → shape builder
_DATA = (
    "seconds",
    "speed_hist",
    "accel_hist",
    "occupancy",
    "static_w",
    "static_sx",
    "static_sy",
    "lane_vx",
    "lane_vy",
    "lane_dir",
    "near_seconds",
    "follow_seconds",
    "ball_slot_seconds",
    "ball_pair",
    "goalie_seconds",
    "dist_hist",
    "bearing",
    "near_count",
    "engaged_count",
    "possession_seconds",
    "their_ball",
    "goalie_y_hist",
    "goalie_fit",
    "totals",
    "trip_w",
)


def _safe_name(name: str) -> str:
    safe = re.sub(r"[^A-Za-z0-9_.-]+", "_", str(name)).strip("._")
    return safe or "default"


class OpponentModel:
    """Histograms of one opponent team, updated once per frame (see the module docstring).

    Args:
        field: The field (preset name or geometry); the grid covers it to its boundary walls.
        config: Parameters.
        name: The opponent's name (the file name under :meth:`save`).

    Example:
        >>> from playbook_agent.world import BallState, RobotState, WorldModel
        >>> from sslenv.field import get_field
        >>> from sslenv.types import Team
        >>> model = OpponentModel("cmdragons2002")
        >>> for k in range(120):
        ...     them = (RobotState(0.5, 0.2, 0.0, 0.0, 0.0, 0.0, True, 0.0, 3),)
        ...     ball = BallState(0.0, 0.0, 0.0, 0.0, True, 0.0)
        ...     model.update(WorldModel(k / 60, (), them, ball, Team.BLUE, get_field("cmdragons2002")))
        >>> round(model.observed_seconds(3), 2), model.robot_ids
        (1.97, [3])
    """

    def __init__(
        self, field: FieldGeometry | str = "cmdragons2002", config: OpponentModelConfig | None = None, name: str = ""
    ) -> None:
        self.field = get_field(field)
        self.config = config or OpponentModelConfig()
        self.name = str(name)
        c = self.config
        self.grid = FieldGrid.for_field(self.field, c.cell_m)
        cap = c.capacity or min(self.field.robots_per_team + 3, 16)
        self.capacity = int(cap)
        self.speed_edges = np.linspace(0.0, c.speed_max, c.speed_bins + 1)
        self.accel_edges = np.linspace(0.0, c.accel_max, c.accel_bins + 1)
        self.speed_edges_fine = np.linspace(0.0, c.speed_max, c.speed_bins * c.fine + 1)
        self.accel_edges_fine = np.linspace(0.0, c.accel_max, c.accel_bins * c.fine + 1)
        diag = math.hypot(2 * self.field.boundary_half_length, self.field.boundary_half_width)
        self.distance_edges = np.arange(0.0, diag + c.distance_bin_m, c.distance_bin_m)
        half = self.field.goal_width / 2 + 0.2
        self.goalie_y_edges = np.linspace(-half, half, int(round(2 * half / 0.02)) + 1)
        self.clock = DecayClock(c.half_life_s)
        self.possession = PossessionTracker()
        self._allocate()
        self.reset()

    # ------------------------------------------------------------------------------------------- storage

    def _allocate(self) -> None:
        n_slots, g, c = self.capacity, self.grid, self.config
        cells = (n_slots, g.nx, g.ny)
        self.seconds = np.zeros(n_slots)
        self.speed_hist = np.zeros((n_slots, c.speed_bins * c.fine))
        self.accel_hist = np.zeros((n_slots, c.accel_bins * c.fine))
        self.occupancy = np.zeros(cells)
        self.static_w = np.zeros(cells)
        self.static_sx = np.zeros(cells)
        self.static_sy = np.zeros(cells)
        self.lane_vx = np.zeros(cells)
        self.lane_vy = np.zeros(cells)
        self.lane_dir = np.zeros(cells + (N_DIRECTIONS,))
        self.near_seconds = np.zeros(n_slots)
        self.follow_seconds = np.zeros(n_slots)
        self.ball_slot_seconds = np.zeros(n_slots)
        # Σw·rx, Σw·ry, Σw·|r|², Σw·bx, Σw·by, Σw·|b|², Σw·r·b (robot r, ball b; weight Σw is ball_slot_seconds)
        self.ball_pair = np.zeros((n_slots, 7))
        self.goalie_seconds = np.zeros(n_slots)
        self.dist_hist = np.zeros((n_slots, len(self.distance_edges) - 1))
        self.bearing = np.zeros((n_slots, 3))  # Σw, Σwφ, Σwφ² of the bearing from their goal centre (rad)
        self.near_count = np.zeros(n_slots + 1)
        self.engaged_count = np.zeros(n_slots + 1)
        self.possession_seconds = np.zeros(3)
        self.their_ball = np.zeros((g.nx, g.ny))
        self.goalie_y_hist = np.zeros(len(self.goalie_y_edges) - 1)
        self.goalie_fit = np.zeros(6)  # Σw, Σw·b, Σw·g, Σw·b², Σw·b·g, Σw·g² (b: ball y, g: goalie y)
        self.totals = np.zeros(3)  # seconds observed, seconds with the ball seen, frames
        n_trips, n_points = c.max_trips, c.trip_points
        self.trip_pts = np.zeros((n_trips, n_points, 2))
        self.trip_w = np.zeros(n_trips)
        self.trip_slot = np.full(n_trips, -1, dtype=np.int64)
        self.trip_duration = np.zeros(n_trips)
        self.positions = np.zeros((c.position_log, 3))  # x, y (m), slot (−1: empty)
        # per-slot continuity state (not saved)
        n_ring, n_trip = 64, c.trip_max_samples  # the window holds up to 64 samples (0.3 s at up to 200 Hz)
        # per-slot velocity windows as plain lists: updated element by element every frame, where NumPy's
        # per-element cost doubled the update (the same float arithmetic either way)
        self._ring = [[[0.0, 0.0, 0.0] for _ in range(n_ring)] for _ in range(n_slots)]  # (t, vx, vy) samples
        self._sums = [[0.0] * 7 for _ in range(n_slots)]  # n, Σt, Σt², Σvx, Σt·vx, Σvy, Σt·vy  (t relative to _t0)
        self._speed_sums = [[0.0, 0.0] for _ in range(n_slots)]  # Σvx, Σvy of the speed window
        self._t0 = [0.0] * n_slots
        self._trip_buf = np.zeros((n_slots, n_trip, 2))

    def reset(self) -> None:
        """Forget everything (a new opponent)."""
        for name in _DATA:
            getattr(self, name)[...] = 0.0
        self.trip_pts[...] = 0.0
        self.trip_slot[...] = -1
        self.trip_duration[...] = 0.0
        self._trip_head = 0
        self.positions[...] = 0.0
        self.positions[:, 2] = -1.0
        self._pos_head = 0
        self._pos_next = -math.inf
        self.slots: dict[int, int] = {}
        self.ignored_ids: set[int] = set()
        self.clock.rescaled()
        self.elapsed_s = 0.0
        self.new_episode()

    def new_episode(self) -> None:
        """Forget the per-robot continuity (a new episode against the same opponent); the data stay."""
        n_slots = self.capacity
        self._last_time: float | None = None
        self._pos_next = -math.inf
        self._live = [False] * n_slots
        self._fresh_since = [math.inf] * n_slots
        self._last_xy = [(0.0, 0.0)] * n_slots
        self._last_t = [0.0] * n_slots
        self._ring_head = [0] * n_slots
        self._ring_n = [0] * n_slots
        self._speed_n = [0] * n_slots
        for row in (*self._sums, *self._speed_sums):
            row[:] = [0.0] * len(row)
        self._trip_n = [0] * n_slots
        self._trip_on = [False] * n_slots
        self._trip_next = [0.0] * n_slots
        self._trip_start = [0.0] * n_slots
        self.possession.reset()

    # ------------------------------------------------------------------------------------------- update

    def update(self, world: WorldModel, their_goalie: int | None = None) -> None:
        """Take one world model (team frame): accumulate this frame's samples.

        Args:
            world: The world model; its ``time`` sets the frame's weight (s since the previous update, at most
                ``max_frame_dt_s``; the first frame weighs nothing).
            their_goalie: Their goalie's id (the referee's), or None to infer it.
        """
        c = self.config
        t = float(world.time)
        if not math.isfinite(t):
            return
        last = self._last_time
        if last is not None and t < last:
            self.new_episode()
            last = None
        dt = 0.0 if last is None else min(t - last, c.max_frame_dt_s)
        self._last_time = t
        if self.clock.advance(dt):
            self._rescale()
        self.elapsed_s += dt
        w = dt * self.clock.gain
        self.totals[2] += 1.0
        self.totals[0] += w

        ball = world.ball
        bx, by = ball.x, ball.y
        ball_ok = ball.visible and ball.age <= 0.3 and math.isfinite(bx) and math.isfinite(by)
        if ball_ok:
            self.totals[1] += w
        grid = self.grid
        gx = self.field.half_length
        slots = self.slots
        live = self._live
        seen = [False] * self.capacity
        near = engaged = 0
        their_nearest = math.inf
        goalie_slot, goalie_d, goalie_y = -1, math.inf, 0.0
        area_x = gx - self.field.defense_depth - 0.15
        area_y = self.field.defense_width / 2 + 0.15
        log = t >= self._pos_next
        if log:
            self._pos_next = t + c.position_log_period_s
        nbins_s, nbins_a = c.speed_bins * c.fine - 1, c.accel_bins * c.fine - 1
        ks, ka = (nbins_s + 1) / c.speed_max, (nbins_a + 1) / c.accel_max
        ndist = len(self.dist_hist[0]) - 1
        for r in world.theirs:
            x, y, vx, vy = r.x, r.y, r.vx, r.vy
            if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(vx) and math.isfinite(vy)):
                continue
            rid = r.id
            s = slots.get(rid)
            if s is None:
                if len(slots) >= self.capacity:
                    self.ignored_ids.add(rid)
                    continue
                s = len(slots)
                slots[rid] = s
            if seen[s] or not (r.visible and r.age <= c.max_age_s):
                continue
            seen[s] = True
            if live[s]:
                lx, ly = self._last_xy[s]
                gap = t - self._last_t[s]
                if gap > c.max_frame_dt_s or math.hypot(x - lx, y - ly) > c.speed_max * gap + c.max_jump_m:
                    self._break(s)
            if not live[s]:
                live[s] = True
                self._fresh_since[s] = t
            self._last_xy[s] = (x, y)
            self._last_t[s] = t
            ix, iy = grid.index(x, y)
            if log:
                h = self._pos_head
                row = self.positions[h]
                row[0], row[1], row[2] = x, y, s
                self._pos_head = h + 1 if h + 1 < c.position_log else 0
            self.seconds[s] += w
            self.occupancy[s, ix, iy] += w
            speed = math.hypot(vx, vy)
            settled = t - self._fresh_since[s] >= c.settle_s
            a, smooth = self._push_velocity(s, t, vx, vy)
            if settled:
                if smooth is not None:
                    self.speed_hist[s, min(int(smooth * ks), nbins_s)] += w
                if speed < c.static_speed:
                    self.static_w[s, ix, iy] += w
                    self.static_sx[s, ix, iy] += w * x
                    self.static_sy[s, ix, iy] += w * y
                elif speed >= c.lane_speed:
                    self.lane_vx[s, ix, iy] += w * vx
                    self.lane_vy[s, ix, iy] += w * vy
                    k = int(math.floor(math.atan2(vy, vx) / (2 * math.pi / N_DIRECTIONS) + 0.5)) % N_DIRECTIONS
                    self.lane_dir[s, ix, iy, k] += w
            if settled and a is not None:
                self.accel_hist[s, min(int(a * ka), nbins_a)] += w
            # distance and bearing from their goal centre (+x in our frame)
            dxg = gx - x
            d = math.hypot(dxg, y)
            self.dist_hist[s, min(int(d / c.distance_bin_m), ndist)] += w
            phi = math.atan2(y, dxg)
            b = self.bearing[s]
            b[0] += w
            b[1] += w * phi
            b[2] += w * phi * phi
            if x > area_x and abs(y) < area_y and d < goalie_d:
                goalie_slot, goalie_d, goalie_y = s, d, y
            if ball_ok:
                dbx, dby = bx - x, by - y
                db = math.hypot(dbx, dby)
                if db < their_nearest:
                    their_nearest = db
                self.ball_slot_seconds[s] += w
                bp = self.ball_pair[s]
                bp[0] += w * x
                bp[1] += w * y
                bp[2] += w * (x * x + y * y)
                bp[3] += w * bx
                bp[4] += w * by
                bp[5] += w * (bx * bx + by * by)
                bp[6] += w * (x * bx + y * by)
                if db <= c.follow_ball_m:
                    self.follow_seconds[s] += w
                if db <= c.near_ball_m:
                    self.near_seconds[s] += w
                    near += 1
                    engaged += 1
                elif db <= c.engage_radius_m and (dbx * vx + dby * vy) / db >= c.closing_speed:
                    engaged += 1
            if settled:
                self._trip(s, t, x, y, speed, w)
        for s in range(len(slots)):
            if live[s] and not seen[s]:
                self._break(s)
        if their_goalie is not None:
            gs = slots.get(their_goalie, -1)
            if gs >= 0 and seen[gs]:
                goalie_slot, goalie_y = gs, self._last_xy[gs][1]
            else:
                goalie_slot = -1
        if goalie_slot >= 0:
            self.goalie_seconds[goalie_slot] += w
            e = self.goalie_y_edges
            k = int((goalie_y - e[0]) / (e[1] - e[0]))
            self.goalie_y_hist[min(max(k, 0), len(e) - 2)] += w
            if ball_ok:
                f = self.goalie_fit
                f[0] += w
                f[1] += w * by
                f[2] += w * goalie_y
                f[3] += w * by * by
                f[4] += w * by * goalie_y
                f[5] += w * goalie_y * goalie_y
        if ball_ok:
            self.near_count[min(near, self.capacity)] += w
            self.engaged_count[min(engaged, self.capacity)] += w
            state = self.possession.update(world)
            k = 0 if state is Possession.THEIRS else 1 if state is Possession.OURS else 2
            self.possession_seconds[k] += w
            if their_nearest <= c.near_ball_m:
                our_nearest = math.inf
                for r in world.ours:
                    d = math.hypot(r.x - bx, r.y - by)
                    if d < our_nearest:
                        our_nearest = d
                if their_nearest < our_nearest:
                    ix, iy = grid.index(bx, by)
                    self.their_ball[ix, iy] += w

    def _break(self, s: int) -> None:
        """Robot slot ``s`` lost continuity: no differencing across the gap, its trip is dropped."""
        self._live[s] = False
        self._fresh_since[s] = math.inf
        self._ring_n[s] = 0
        self._ring_head[s] = 0
        self._speed_n[s] = 0
        self._sums[s][:] = [0.0] * 7
        self._speed_sums[s][:] = [0.0, 0.0]
        self._trip_on[s] = False
        self._trip_n[s] = 0

    def _push_velocity(self, s: int, t: float, vx: float, vy: float) -> tuple[float | None, float | None]:
        """Add a velocity sample to slot ``s``'s windows: the regression window (the last ``accel_window_s``)
        and the mean-velocity window (the last ``speed_window_s``, its newest part).

        Returns:
            (acceleration magnitude (m/s²), speed of the mean velocity (m/s)), each None until its window
            spans at least 80 % of its length.
        """
        size = len(self._ring[s])
        sums = self._sums[s]
        ring = self._ring[s]
        n = self._ring_n[s]
        nb = self._speed_n[s]
        if n == 0:
            self._t0[s] = t
        tr = t - self._t0[s]
        head = self._ring_head[s]
        window = self.config.accel_window_s
        # drop the oldest samples: when the ring is full, and those older than the window
        while n > 0:
            old = head - n
            if old < 0:
                old += size
            ot, ovx, ovy = ring[old]
            if n < size and ot >= tr - window - 1e-9:
                break
            sums[0] -= 1.0
            sums[1] -= ot
            sums[2] -= ot * ot
            sums[3] -= ovx
            sums[4] -= ot * ovx
            sums[5] -= ovy
            sums[6] -= ot * ovy
            n -= 1
        if nb > n:  # the ring dropped samples of the speed window too
            nb = n
            sb = self._speed_sums[s]
            sb[0] = sb[1] = 0.0
            for j in range(nb):
                sample = ring[head - 1 - j]
                sb[0] += sample[1]
                sb[1] += sample[2]
        sample = ring[head]
        sample[0], sample[1], sample[2] = tr, vx, vy
        sums[0] += 1.0
        sums[1] += tr
        sums[2] += tr * tr
        sums[3] += vx
        sums[4] += tr * vx
        sums[5] += vy
        sums[6] += tr * vy
        n += 1
        nb += 1
        sb = self._speed_sums[s]
        sb[0] += vx
        sb[1] += vy
        swin = self.config.speed_window_s
        while nb > 1:
            old = head + 1 - nb
            if old < 0:
                old += size
            sample = ring[old]
            if sample[0] >= tr - swin - 1e-9:
                break
            sb[0] -= sample[1]
            sb[1] -= sample[2]
            nb -= 1
        self._ring_n[s] = n
        self._speed_n[s] = nb
        self._ring_head[s] = head + 1 if head + 1 < size else 0
        old = head + 1 - nb
        if old < 0:
            old += size
        speed = math.hypot(sb[0], sb[1]) / nb if tr - ring[old][0] >= 0.8 * swin - 1e-9 else None
        old = head + 1 - n
        if old < 0:
            old += size
        if n < 4 or tr - ring[old][0] < 0.8 * window - 1e-9:
            return None, speed
        nn, st, stt = sums[0], sums[1], sums[2]
        den = stt - st * st / nn
        if den <= 1e-12:
            return None, speed
        ax = (sums[4] - st * sums[3] / nn) / den
        ay = (sums[6] - st * sums[5] / nn) / den
        return math.hypot(ax, ay), speed

    def _trip(self, s: int, t: float, x: float, y: float, speed: float, w: float) -> None:
        c = self.config
        if not self._trip_on[s]:
            if speed > c.trip_start_speed:
                self._trip_on[s] = True
                self._trip_n[s] = 1
                self._trip_buf[s, 0] = (x, y)
                self._trip_next[s] = t + c.trip_sample_s
                self._trip_start[s] = t
            return
        n = self._trip_n[s]
        if t >= self._trip_next[s] and n < c.trip_max_samples:
            self._trip_buf[s, n] = (x, y)
            self._trip_n[s] = n = n + 1
            self._trip_next[s] = t + c.trip_sample_s
        if speed < c.trip_stop_speed or n >= c.trip_max_samples:
            if n < c.trip_max_samples:
                self._trip_buf[s, n] = (x, y)
                n += 1
            self._close_trip(s, n, t - self._trip_start[s])
            self._trip_on[s] = False
            self._trip_n[s] = 0

    def _close_trip(self, s: int, n: int, duration: float) -> None:
        """Resample slot ``s``'s trip (``n`` points) to ``trip_points`` points by arc length and store it."""
        c = self.config
        if n < 2:
            return
        pts = self._trip_buf[s, :n]
        seg = np.hypot(np.diff(pts[:, 0]), np.diff(pts[:, 1]))
        length = float(seg.sum())
        if length < c.trip_min_length_m:
            return
        arc = np.concatenate(([0.0], np.cumsum(seg)))
        u = np.linspace(0.0, length, c.trip_points)
        h = self._trip_head
        self.trip_pts[h, :, 0] = np.interp(u, arc, pts[:, 0])
        self.trip_pts[h, :, 1] = np.interp(u, arc, pts[:, 1])
        self.trip_w[h] = self.clock.gain
        self.trip_slot[h] = s
        self.trip_duration[h] = duration
        self._trip_head = (h + 1) % c.max_trips

    def _rescale(self) -> None:
        k = self.clock.scale
        for name in _DATA:
            if name == "totals":
                self.totals[:2] *= k
            else:
                getattr(self, name)[...] *= k
        self.clock.rescaled()

    # ------------------------------------------------------------------------------------------- reading

    @property
    def robot_ids(self) -> list[int]:
        """Ids of the opponents seen (slot order)."""
        return sorted(self.slots, key=self.slots.get)

    def slot(self, robot_id: int) -> int | None:
        """The slot of ``robot_id``, None when never seen."""
        return self.slots.get(robot_id)

    def _pick(self, array: np.ndarray, robot_id: int | None) -> np.ndarray:
        """``array`` (slot-first) for one robot, or summed over the team; in current weights (s)."""
        if robot_id is None:
            return array.sum(axis=0) * self.clock.scale
        s = self.slots.get(robot_id)
        if s is None:
            return np.zeros(array.shape[1:])
        return array[s] * self.clock.scale

    def observed_seconds(self, robot_id: int | None = None) -> float:
        """Decayed seconds the robot (or, with None, the team: the frames) was observed — the model's basic
        confidence (s)."""
        if robot_id is None:
            return float(self.totals[0] * self.clock.scale)
        s = self.slots.get(robot_id)
        return 0.0 if s is None else float(self.seconds[s] * self.clock.scale)

    def confidence(self, robot_id: int | None = None) -> float:
        """Alias of :meth:`observed_seconds`."""
        return self.observed_seconds(robot_id)

    @property
    def ball_seconds(self) -> float:
        """Decayed seconds with the ball seen (the base of the ball statistics) (s)."""
        return float(self.totals[1] * self.clock.scale)

    def speed_histogram(self, robot_id: int | None = None, fine: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """(bin edges (m/s), seconds per bin) of one robot or the team: the ``speed_bins`` (50) bins, or with
        ``fine`` the internal ones."""
        h = self._pick(self.speed_hist, robot_id)
        if fine:
            return self.speed_edges_fine, h
        return self.speed_edges, h.reshape(self.config.speed_bins, self.config.fine).sum(axis=1)

    def accel_histogram(self, robot_id: int | None = None, fine: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """(bin edges (m/s²), seconds per bin) of one robot or the team (``fine``: the internal bins)."""
        h = self._pick(self.accel_hist, robot_id)
        if fine:
            return self.accel_edges_fine, h
        return self.accel_edges, h.reshape(self.config.accel_bins, self.config.fine).sum(axis=1)

    def occupancy_grid(self, robot_id: int | None = None) -> np.ndarray:
        """Seconds per cell, shape (nx, ny) (index [ix, iy]; see :attr:`grid`)."""
        return self._pick(self.occupancy, robot_id)

    def static_grid(self, robot_id: int | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(seconds, mean x, mean y) of the static samples per cell (means NaN where empty)."""
        wgt = self._pick(self.static_w, robot_id)
        sx = self._pick(self.static_sx, robot_id)
        sy = self._pick(self.static_sy, robot_id)
        with np.errstate(invalid="ignore", divide="ignore"):
            return wgt, np.where(wgt > 0, sx / wgt, np.nan), np.where(wgt > 0, sy / wgt, np.nan)

    def lane_grid(self, robot_id: int | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(moving seconds, mean vx, mean vy (m/s), direction histogram (nx, ny, 8) (s)) per cell."""
        dirs = self._pick(self.lane_dir, robot_id)
        wgt = dirs.sum(axis=-1)
        vx = self._pick(self.lane_vx, robot_id)
        vy = self._pick(self.lane_vy, robot_id)
        with np.errstate(invalid="ignore", divide="ignore"):
            return wgt, np.where(wgt > 0, vx / wgt, 0.0), np.where(wgt > 0, vy / wgt, 0.0), dirs

    def distance_histogram(self, robot_id: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(bin edges (m), seconds per bin) of the distance from their goal centre."""
        return self.distance_edges, self._pick(self.dist_hist, robot_id)

    def trips(self) -> list[tuple[int, np.ndarray, float, float]]:
        """Stored trips: (robot id, points (trip_points, 2) (m), decayed weight (trips), duration (s))."""
        ids = {s: rid for rid, s in self.slots.items()}
        k = self.clock.scale
        return [
            (
                ids[int(self.trip_slot[h])],
                self.trip_pts[h].copy(),
                float(self.trip_w[h] * k),
                float(self.trip_duration[h]),
            )
            for h in range(self.config.max_trips)
            if self.trip_slot[h] >= 0 and int(self.trip_slot[h]) in ids
        ]

    def position_log(self) -> dict[int, np.ndarray]:
        """The logged raw positions per robot id: arrays of shape (n, 2) (m), oldest first."""
        ids = {s: rid for rid, s in self.slots.items()}
        order = np.roll(np.arange(len(self.positions)), -self._pos_head)
        rows = self.positions[order]
        return {ids[s]: rows[rows[:, 2] == s, :2].copy() for s in sorted(ids)}

    # ------------------------------------------------------------------------------------------- files

    def path_for(self, directory: str | Path, opponent: str | None = None) -> Path:
        """``<directory>/<opponent or name>.npz`` (the name made file-safe)."""
        return Path(directory) / f"{_safe_name(opponent if opponent is not None else self.name)}.npz"

    def save(self, directory: str | Path, opponent: str | None = None) -> Path:
        """Write the model to ``<directory>/<opponent>.npz`` (default: its :attr:`name`); returns the path."""
        path = self.path_for(directory, opponent)
        path.parent.mkdir(parents=True, exist_ok=True)
        self._rescale()  # store current weights (gain 1)
        meta = {
            "format": _FORMAT,
            "name": self.name if opponent is None else opponent,
            "config": self.config.to_dict(),
            "field": asdict(self.field),
            "slots": {str(k): v for k, v in self.slots.items()},
            "ignored_ids": sorted(self.ignored_ids),
            "trip_head": self._trip_head,
            "position_head": self._pos_head,
            "elapsed_s": self.elapsed_s,
        }
        arrays = {name: getattr(self, name) for name in _DATA}
        arrays.update(
            trip_pts=self.trip_pts, trip_slot=self.trip_slot, trip_duration=self.trip_duration, positions=self.positions
        )
        tmp = path.with_name(path.name + ".tmp.npz")
        np.savez_compressed(tmp, meta=np.array(json.dumps(meta)), **arrays)
        tmp.replace(path)
        return path

    @classmethod
    def load(cls, directory: str | Path, opponent: str, config: OpponentModelConfig | None = None) -> OpponentModel:
        """The model saved for ``opponent`` under ``directory`` (or a file path ending ``.npz``).

        Args:
            directory: The directory (or the file).
            opponent: The opponent's name.
            config: Override the saved parameters that do not change array shapes (e.g. the half-life);
                None keeps the saved ones.

        Raises:
            FileNotFoundError: when there is no file; ValueError: for a file that is not a model or whose
                arrays do not fit.
        """
        p = Path(directory)
        path = p if p.suffix == ".npz" and p.is_file() else p / f"{_safe_name(opponent)}.npz"
        if not path.is_file():
            raise FileNotFoundError(f"no opponent model for {opponent!r} at {path}")
        try:
            data = np.load(path, allow_pickle=False)
            meta = json.loads(str(data["meta"]))
        except (OSError, ValueError, KeyError) as error:
            raise ValueError(f"{path}: not an opponent model ({error})") from None
        if meta.get("format") != _FORMAT:
            raise ValueError(f"{path}: unknown opponent model format {meta.get('format')!r}")
        saved = OpponentModelConfig.from_dict(meta["config"])
        if config is not None:
            shape_keys = ("cell_m", "speed_bins", "speed_max", "accel_bins", "accel_max", "distance_bin_m", "fine")
            shape_keys += ("trip_points", "max_trips", "capacity", "trip_max_samples", "position_log")
            changed = [k for k in shape_keys if getattr(config, k) != getattr(saved, k)]
            if changed:
                raise ValueError(f"{path}: config changes array shapes ({', '.join(changed)}); load without it")
            saved = config
        field = FieldGeometry(**meta["field"])
        model = cls(field, saved, meta.get("name", opponent))
        for name in _DATA + ("trip_pts", "trip_slot", "trip_duration", "positions"):
            target = getattr(model, name)
            if name not in data or data[name].shape != target.shape:
                raise ValueError(f"{path}: array {name!r} missing or of the wrong shape")
            target[...] = data[name]
        model.slots = {int(k): int(v) for k, v in meta["slots"].items()}
        model.ignored_ids = set(int(i) for i in meta.get("ignored_ids", ()))
        model._trip_head = int(meta.get("trip_head", 0)) % saved.max_trips
        model._pos_head = int(meta.get("position_head", 0)) % saved.position_log
        model.elapsed_s = float(meta.get("elapsed_s", 0.0))
        return model


def bench_update(n_frames: int = 3000, n_opponents: int = 5, field: str = "cmdragons2002", seed: int = 0) -> dict:
    """Time :meth:`OpponentModel.update` on synthetic world models (robots on random smooth paths at 60 Hz,
    the ball among them; world models built before the timing).

    Args:
        n_frames: Frames timed (after 60 warm-up frames).
        n_opponents: Opponent robots per frame.
        field: Field preset.
        seed: Seed of the paths.

    Returns:
        ``{"frames", "opponents", "median_ms", "mean_ms", "p95_ms", "max_ms", "field"}`` (ms per update).
    """
    from playbook_agent.world import BallState, RobotState
    from sslenv.types import Team

    f = get_field(field)
    rng = np.random.default_rng(seed)
    dt = 1.0 / 60.0
    total = n_frames + 60
    phase = rng.uniform(0, 2 * np.pi, (n_opponents, 2))
    freq = rng.uniform(0.1, 0.6, (n_opponents, 2))
    worlds = []
    for k in range(total):
        t = k * dt
        them = []
        for i in range(n_opponents):
            x = 0.8 * f.half_length * math.sin(freq[i, 0] * t + phase[i, 0])
            y = 0.8 * f.half_width * math.sin(freq[i, 1] * t + phase[i, 1])
            vx = 0.8 * f.half_length * freq[i, 0] * math.cos(freq[i, 0] * t + phase[i, 0])
            vy = 0.8 * f.half_width * freq[i, 1] * math.cos(freq[i, 1] * t + phase[i, 1])
            them.append(RobotState(x, y, 0.0, vx, vy, 0.0, True, 0.0, i))
        ball = BallState(them[0].x + 0.1, them[0].y, 0.0, 0.0, True, 0.0)
        ours = (RobotState(-1.0, 0.0, 0.0, 0.0, 0.0, 0.0, True, 0.0, 0),)
        worlds.append(WorldModel(t, ours, tuple(them), ball, Team.BLUE, f))
    model = OpponentModel(f)
    for w in worlds[:60]:
        model.update(w)
    times = np.empty(n_frames)
    clock = time.perf_counter
    for k, w in enumerate(worlds[60:]):
        t0 = clock()
        model.update(w)
        times[k] = clock() - t0
    ms = times * 1e3
    return {
        "frames": int(n_frames),
        "opponents": int(n_opponents),
        "field": f.name,
        "median_ms": round(float(np.median(ms)), 4),
        "mean_ms": round(float(ms.mean()), 4),
        "p95_ms": round(float(np.percentile(ms, 95)), 4),
        "max_ms": round(float(ms.max()), 4),
    }
