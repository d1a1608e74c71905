"""Top-down pygame rendering of a match: field, goals, robots, ball and a status bar.

The renderer draws in the league frame (metres, origin at the centre spot, x along the length) with +y up on
screen. The static field (carpet, lines, goals, walls) is drawn once to a background surface; each
:meth:`FieldRenderer.draw` blits it and adds the moving parts, so a frame costs well under a millisecond or
two at 720 px.

pygame is imported lazily, when a renderer is created, so ``import sslenv.render`` works without it.
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, ClassVar, Self

import numpy as np

if TYPE_CHECKING:
    from sslenv.field import FieldGeometry
    from sslenv.robots import RobotSpec
    from sslenv.types import RefereeState

__all__ = ["RENDER_MODES", "FieldRenderer"]

RENDER_MODES = ("rgb_array", "human")

Color = tuple[int, int, int]

BAR_HEIGHT_PX = 28
"""Height of the status bar at the top of every frame (px)."""
MARGIN_PX = 8
"""Border around the drawn area, outside the boundary (px); holds the walls on a walled field."""
BALL_RADIUS_M = 0.0215
"""Radius of a golf ball (m)."""
MIN_BALL_RADIUS_PX = 3
MIN_ROBOT_RADIUS_PX = 4

CARPET: Color = (24, 122, 44)
GOAL_FLOOR: Color = (20, 104, 38)
OUTSIDE: Color = (38, 42, 40)
LINE: Color = (240, 240, 240)
WALL: Color = (150, 150, 150)
GOAL_POST: Color = (64, 64, 64)
BAR_BG: Color = (22, 22, 26)
BAR_TEXT: Color = (230, 230, 230)
BLUE: Color = (30, 90, 255)
YELLOW: Color = (250, 220, 20)
BLUE_TEXT: Color = (110, 160, 255)
KICKER: Color = (25, 25, 25)
BALL: Color = (255, 140, 0)
BALL_EDGE: Color = (150, 70, 0)
PLACEMENT: Color = (255, 60, 200)

_KICKER_HALF_ANGLE = math.radians(50.0)
"""Half the angle subtended by the flat kicker face at the robot centre (rad)."""
_RGB_MASKS = (0x0000FF, 0x00FF00, 0xFF0000, 0)
"""Channel masks of a 24-bit surface whose bytes are R, G, B in memory (little-endian hosts)."""
_PIXEL_CLAMP = 100_000
"""Pixel coordinates are clamped to ±this so absurd positions cannot overflow pygame's C ints."""


def _import_pygame() -> Any:
    """Import pygame (pygame-ce) or raise an ImportError that says how to install it."""
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    try:
        import pygame
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(
            "sslenv.render needs pygame: install it with `pip install pygame-ce` "
            '(or the render extra: `pip install -e ".[render]"`)'
        ) from exc
    return pygame


def _use_dummy_video_driver_if_headless() -> None:
    """Select SDL's dummy video driver when no display server is reachable.

    Only on X11/Wayland platforms (not Windows or macOS, which have no ``DISPLAY``), and only when the user
    has not chosen a driver with ``SDL_VIDEODRIVER``. Must run before ``pygame.display`` is initialised.
    """
    if sys.platform.startswith(("win", "darwin")):
        return
    if os.environ.get("SDL_VIDEODRIVER"):
        return
    if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
        return
    os.environ["SDL_VIDEODRIVER"] = "dummy"


def _fade(color: Color, toward: Color, keep: float) -> Color:
    """``color`` blended toward ``toward``, keeping the fraction ``keep`` of it."""
    return tuple(round(keep * c + (1.0 - keep) * t) for c, t in zip(color, toward))  # type: ignore[return-value]


def _mmss(seconds: float) -> str:
    """``seconds`` as ``mm:ss`` (with a leading minus for negative values, e.g. overtime)."""
    sign = "-" if seconds < 0 else ""
    total = math.ceil(abs(seconds) - 1e-9) if abs(seconds) > 0 else 0
    return f"{sign}{total // 60:02d}:{total % 60:02d}"


class FieldRenderer:
    """Draws frames of a match to RGB arrays and, in ``"human"`` mode, to a window.

    Args:
        field: Field geometry to draw.
        specs: One ``RobotSpec`` per robot, blue robots first, then yellow (same order as the ``robots``
            rows given to :meth:`draw`). Used for the body radius and the drive type (diffbots are marked
            with a square outline).
        n_blue: Number of blue robots at the start of ``specs``.
        width_px: Width of the frames (px). The height follows from the field's aspect ratio (boundary
            included) plus a 28 px status bar.
        mode: ``"rgb_array"`` (offscreen only) or ``"human"`` (also shows every frame in a pygame window).
            On a Linux machine without ``DISPLAY`` the window goes to SDL's dummy driver, unless
            ``SDL_VIDEODRIVER`` is set.

    Attributes:
        width: Frame width (px).
        height: Frame height (px), status bar included.
        scale: Pixels per metre.

    Raises:
        ImportError: when pygame is not installed.
        ValueError: for an unknown mode, a too small width or an ``n_blue`` outside ``[0, len(specs)]``.
    """

    metadata: ClassVar[dict[str, list[str]]] = {"render_modes": list(RENDER_MODES)}

    def __init__(
        self,
        field: FieldGeometry,
        specs: Sequence[RobotSpec],
        n_blue: int,
        width_px: int = 720,
        mode: str = "rgb_array",
    ) -> None:
        if mode not in RENDER_MODES:
            raise ValueError(f"unknown render mode {mode!r}; expected one of {RENDER_MODES}")
        width_px = int(width_px)
        if width_px < 4 * MARGIN_PX:
            raise ValueError(f"width_px must be at least {4 * MARGIN_PX}, got {width_px}")
        self.specs: tuple[RobotSpec, ...] = tuple(specs)
        if not 0 <= n_blue <= len(self.specs):
            raise ValueError(f"n_blue must be in [0, {len(self.specs)}], got {n_blue}")
        self.field = field
        self.n_blue = int(n_blue)
        self.mode = mode
        if mode == "human":
            _use_dummy_video_driver_if_headless()
        pg = _import_pygame()
        self._pg = pg
        pg.font.init()

        # Drawn extent: the boundary, and the goals where they stick out past it (walled 2002 field).
        self._extent_x = max(field.boundary_half_length, field.half_length + field.goal_depth)
        self._extent_y = field.boundary_half_width
        self.width = width_px
        self.scale = (width_px - 2 * MARGIN_PX) / (2.0 * self._extent_x)
        field_h = round(2.0 * self._extent_y * self.scale) + 2 * MARGIN_PX
        self.height = BAR_HEIGHT_PX + field_h
        self._ox = width_px / 2.0
        self._oy = BAR_HEIGHT_PX + field_h / 2.0

        # 24-bit surfaces with the bytes in R, G, B order: a frame is then one copy of the pixel buffer.
        self._canvas = pg.Surface((self.width, self.height), 0, 24, _RGB_MASKS)
        self._background = pg.Surface((self.width, self.height), 0, 24, _RGB_MASKS)
        self._raw_rgb = self._buffer_is_rgb()
        self._font_size = max(10, min(20, width_px // 40))
        self._bar_font = pg.font.Font(None, self._font_size + 4)
        self._text_cache: dict[tuple[str, Color], Any] = {}

        self._ball_r = max(MIN_BALL_RADIUS_PX, round(BALL_RADIUS_M * self.scale))
        self._robot_style = self._make_robot_styles()
        self._draw_background()

        self._window: Any = None
        if mode == "human":
            pg.display.init()
            self._window = pg.display.set_mode((self.width, self.height))
            pg.display.set_caption(f"sslenv — {field.name}")
        self._closed = False

    # ------------------------------------------------------------------ geometry

    def to_pixel(self, x: float, y: float) -> tuple[int, int]:
        """Pixel (column, row) of the league-frame point ``(x, y)`` (m); +y is up on screen."""
        px = round(self._ox + x * self.scale)
        py = round(self._oy - y * self.scale)
        return (
            min(max(px, -_PIXEL_CLAMP), _PIXEL_CLAMP),
            min(max(py, -_PIXEL_CLAMP), _PIXEL_CLAMP),
        )

    def _len(self, metres: float, minimum: int = 1) -> int:
        """A length (m) in whole pixels, at least ``minimum``."""
        return max(minimum, round(metres * self.scale))

    def _rect(self, x0: float, y0: float, x1: float, y1: float) -> Any:
        """pygame Rect covering the league-frame box ``[x0, x1] × [y0, y1]`` (m)."""
        c0, r0 = self.to_pixel(min(x0, x1), max(y0, y1))
        c1, r1 = self.to_pixel(max(x0, x1), min(y0, y1))
        return self._pg.Rect(c0, r0, c1 - c0, r1 - r0)

    # ------------------------------------------------------------------ static parts

    def _text(self, text: str, color: Color) -> Any:
        """Status-bar text rendered in ``color`` (cached)."""
        key = (text, color)
        surf = self._text_cache.get(key)
        if surf is None:
            if len(self._text_cache) > 512:  # the clock strings change every frame: keep the cache bounded
                self._text_cache.clear()
            surf = self._bar_font.render(text, True, color)
            self._text_cache[key] = surf
        return surf

    def _make_robot_styles(self) -> list[dict[str, Any]]:
        """Per-robot constants: colours, pixel radius, id label, drive marker."""
        pg = self._pg
        styles: list[dict[str, Any]] = []
        fonts: dict[int, Any] = {}
        for i, spec in enumerate(self.specs):
            blue = i < self.n_blue
            robot_id = i if blue else i - self.n_blue
            r_px = max(MIN_ROBOT_RADIUS_PX, round(spec.radius * self.scale))
            size = max(9, round(1.25 * r_px))
            if size not in fonts:
                fonts[size] = pg.font.Font(None, size)
            body = BLUE if blue else YELLOW
            text_color = (255, 255, 255) if blue else (0, 0, 0)
            label = fonts[size].render(str(robot_id), True, text_color)
            styles.append(
                {
                    "body": body,
                    "faded": _fade(body, CARPET, 0.35),
                    "r": r_px,
                    "diff": spec.is_diff,
                    "label": label,
                    "label_half": (label.get_width() // 2, label.get_height() // 2),
                    "kick_w": max(1, r_px // 4),
                    "square": 0.55 * r_px,  # half side of the diffbot marker (px)
                }
            )
        return styles

    def _draw_background(self) -> None:
        """Draw the static field to the background surface (once)."""
        pg, f, bg = self._pg, self.field, self._background
        bg.fill(OUTSIDE)
        bg.fill(BAR_BG, pg.Rect(0, 0, self.width, BAR_HEIGHT_PX))
        hl, hw = f.half_length, f.half_width
        bhl, bhw = f.boundary_half_length, f.boundary_half_width
        line_w = self._len(0.01, 1) if self.scale * 0.01 >= 1.5 else 1
        line_w = max(1, min(line_w, 3))
        post_w = max(2, self._len(0.02))
        gw2 = f.goal_width / 2

        # Carpet out to the boundary, and the goal floors.
        bg.fill(CARPET, self._rect(-bhl, -bhw, bhl, bhw))
        for sign in (-1.0, 1.0):
            bg.fill(GOAL_FLOOR, self._rect(sign * hl, -gw2, sign * (hl + f.goal_depth), gw2))

        # Walls: a grey border around the boundary (on the lines for the 2002 field), open at the goal mouths.
        if f.walls:
            wall_w = MARGIN_PX
            outer = self._rect(-bhl, -bhw, bhl, bhw).inflate(2 * wall_w, 2 * wall_w)
            pg.draw.rect(bg, WALL, outer, wall_w)
            for sign in (-1.0, 1.0):
                # re-open the goal mouths, then the goal walls are drawn below with the posts
                mouth = self._rect(sign * hl, -gw2, sign * (hl + f.goal_depth), gw2)
                bg.fill(GOAL_FLOOR, mouth)

        # Field lines.
        pg.draw.rect(bg, LINE, self._rect(-hl, -hw, hl, hw), line_w)
        pg.draw.line(bg, LINE, self.to_pixel(0.0, hw), self.to_pixel(0.0, -hw), line_w)
        pg.draw.circle(bg, LINE, self.to_pixel(0.0, 0.0), self._len(f.center_circle_radius), line_w)
        pg.draw.circle(bg, LINE, self.to_pixel(0.0, 0.0), max(1, line_w))
        dw2 = f.defense_width / 2
        for sign in (-1.0, 1.0):
            x_in = sign * (hl - f.defense_depth)
            pts = [
                self.to_pixel(sign * hl, dw2),
                self.to_pixel(x_in, dw2),
                self.to_pixel(x_in, -dw2),
                self.to_pixel(sign * hl, -dw2),
            ]
            pg.draw.lines(bg, LINE, False, pts, line_w)

        # Goals: posts and the goal's side and back walls in dark grey, just outside the goal box.
        for sign in (-1.0, 1.0):
            box = self._rect(sign * hl, -gw2, sign * (hl + f.goal_depth), gw2)
            left, right = (box.left, box.right + post_w) if sign > 0 else (box.left - post_w, box.right)
            pg.draw.rect(bg, GOAL_POST, pg.Rect(left, box.top - post_w, right - left, post_w))  # side at +y
            pg.draw.rect(bg, GOAL_POST, pg.Rect(left, box.bottom, right - left, post_w))  # side at -y
            back_x = box.right if sign > 0 else box.left - post_w
            pg.draw.rect(bg, GOAL_POST, pg.Rect(back_x, box.top - post_w, post_w, box.height + 2 * post_w))

    # ------------------------------------------------------------------ frame

    def draw(
        self,
        robots: np.ndarray,
        ball: np.ndarray,
        referee: RefereeState | None = None,
        time_s: float | None = None,
        robot_seen: np.ndarray | None = None,
    ) -> np.ndarray:
        """Draw one frame.

        Args:
            robots: Shape (N, >=3): x (m), y (m), orientation (rad, counter-clockwise from +x) per robot,
                blue robots first, then yellow, N = ``len(specs)``. Rows with a non-finite x or y are skipped.
            ball: Shape (>=2,): ball x, y (m). Not drawn if non-finite.
            referee: Referee state for the status bar (score, command, stage, stage time left); also marks a
                ball-placement target and tints the back of each goal with the colour of its defender.
            time_s: Simulation time (s) shown in the status bar, if given.
            robot_seen: Shape (N,) booleans; robots marked False (not seen by vision) are drawn faded with
                an outline. Default: all seen.

        Returns:
            The frame as an (height, width, 3) uint8 RGB array (a fresh copy).

        Raises:
            RuntimeError: after :meth:`close`.
            ValueError: for arrays of the wrong shape.
        """
        if self._closed:
            raise RuntimeError("FieldRenderer.draw() called after close()")
        pg = self._pg
        robots = np.asarray(robots, dtype=float)
        n = len(self.specs)
        if robots.ndim != 2 or robots.shape[0] != n or robots.shape[1] < 3:
            raise ValueError(f"robots must have shape ({n}, >=3) (x, y, orientation), got {robots.shape}")
        ball = np.asarray(ball, dtype=float).reshape(-1)
        if ball.shape[0] < 2:
            raise ValueError(f"ball must have at least 2 entries (x, y), got shape {ball.shape}")
        if robot_seen is None:
            seen = [True] * n
        else:
            seen_arr = np.asarray(robot_seen, dtype=bool).reshape(-1)
            if seen_arr.shape[0] != n:
                raise ValueError(f"robot_seen must have {n} entries, got {seen_arr.shape[0]}")
            seen = seen_arr.tolist()

        canvas = self._canvas
        canvas.blit(self._background, (0, 0))
        if referee is not None:
            self._draw_referee_marks(referee)

        circle, polygon, line = pg.draw.circle, pg.draw.polygon, pg.draw.line
        ox, oy, s = self._ox, self._oy, self.scale
        for (x, y, theta), style, is_seen in zip(robots[:, :3].tolist(), self._robot_style, seen):
            if not (math.isfinite(x) and math.isfinite(y)):
                continue
            cx = min(max(round(ox + x * s), -_PIXEL_CLAMP), _PIXEL_CLAMP)
            cy = min(max(round(oy - y * s), -_PIXEL_CLAMP), _PIXEL_CLAMP)
            r = style["r"]
            if not math.isfinite(theta):
                theta = 0.0
            if is_seen:
                circle(canvas, style["body"], (cx, cy), r)
            else:
                circle(canvas, style["faded"], (cx, cy), r)
                circle(canvas, style["body"], (cx, cy), r, max(1, r // 5))
            # Kicker: the flat front of the robot, a dark circular segment cut off by a chord.
            arc = [
                (cx + r * math.cos(theta + a), cy - r * math.sin(theta + a))
                for a in (
                    -_KICKER_HALF_ANGLE,
                    -0.5 * _KICKER_HALF_ANGLE,
                    0.0,
                    0.5 * _KICKER_HALF_ANGLE,
                    _KICKER_HALF_ANGLE,
                )
            ]
            polygon(canvas, KICKER, arc)
            line(canvas, KICKER, arc[0], arc[-1], style["kick_w"])
            if style["diff"]:
                h = style["square"]
                c, sn = math.cos(theta), math.sin(theta)
                corners = [
                    (cx + h * (c * u - sn * v), cy - h * (sn * u + c * v))
                    for u, v in ((1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0))
                ]
                polygon(canvas, KICKER, corners, 1)
            hx, hy = style["label_half"]
            canvas.blit(style["label"], (cx - hx, cy - hy))

        bx, by = float(ball[0]), float(ball[1])
        if math.isfinite(bx) and math.isfinite(by):
            center = self.to_pixel(bx, by)
            circle(canvas, BALL, center, self._ball_r)
            if self._ball_r >= 4:
                circle(canvas, BALL_EDGE, center, self._ball_r, 1)

        self._draw_status(referee, time_s)

        if self._window is not None:
            self._window.blit(canvas, (0, 0))
            pg.display.flip()
            pg.event.pump()

        return self._grab()

    def _buffer_is_rgb(self) -> bool:
        """True when the canvas's pixel buffer holds plain R, G, B bytes (checked, not assumed)."""
        self._canvas.fill((0, 0, 0))
        self._canvas.set_at((1, 0), (11, 22, 33))
        ok = self._canvas.get_bitsize() == 24 and self._grab_buffer()[0, 1].tolist() == [11, 22, 33]
        self._canvas.fill((0, 0, 0))
        return ok

    def _grab_buffer(self) -> np.ndarray:
        """Copy of the canvas's pixel buffer as (height, width, 3) uint8, in the surface's byte order."""
        proxy = self._canvas.get_buffer()  # locks the surface until the proxy is released
        rows = np.frombuffer(proxy, dtype=np.uint8).reshape(self.height, self._canvas.get_pitch())
        frame = rows[:, : 3 * self.width].reshape(self.height, self.width, 3).copy()
        del rows, proxy
        return frame

    def _grab(self) -> np.ndarray:
        """The canvas as a fresh (height, width, 3) uint8 RGB array."""
        if self._raw_rgb:
            return self._grab_buffer()
        buf = self._pg.image.tobytes(self._canvas, "RGB")
        return np.frombuffer(buf, dtype=np.uint8).reshape(self.height, self.width, 3).copy()

    def _draw_referee_marks(self, referee: RefereeState) -> None:
        """Tint the back of each goal with its defender's colour; mark a ball-placement target."""
        pg, f = self._pg, self.field
        gw2 = f.goal_width / 2
        stripe = max(2, self._len(0.02))
        for sign in (-1.0, 1.0):
            blue_here = referee.blue_on_positive_half == (sign > 0)
            x_back = sign * (f.half_length + f.goal_depth)
            box = self._rect(x_back - sign * stripe / self.scale, -gw2, x_back, gw2)
            self._canvas.fill(BLUE if blue_here else YELLOW, box)
        target = referee.designated_position
        if target is not None:
            cx, cy = self.to_pixel(float(target[0]), float(target[1]))
            d = max(4, self._ball_r + 2)
            pg.draw.line(self._canvas, PLACEMENT, (cx - d, cy - d), (cx + d, cy + d), 2)
            pg.draw.line(self._canvas, PLACEMENT, (cx - d, cy + d), (cx + d, cy - d), 2)

    def _draw_status(self, referee: RefereeState | None, time_s: float | None) -> None:
        """Status bar: ``BLUE s : s YELLOW``, the referee command, the stage and its time left, the time."""
        canvas = self._canvas
        mid = BAR_HEIGHT_PX // 2
        x = 6
        score = "  -  :  -  " if referee is None else f"  {referee.score_blue} : {referee.score_yellow}  "
        for text, color in (("BLUE", BLUE_TEXT), (score, BAR_TEXT), ("YELLOW", YELLOW)):
            surf = self._text(text, color)
            canvas.blit(surf, (x, mid - surf.get_height() // 2))
            x += surf.get_width()
        x += 14
        right_parts: list[str] = []
        if referee is not None:
            right_parts.append(f"{referee.stage.name} {_mmss(referee.stage_time_left)}")
        if time_s is not None:
            right_parts.append(f"t={time_s:.1f}s")
        right_x = self.width
        if right_parts:
            surf = self._text("   ".join(right_parts), BAR_TEXT)
            right_x = self.width - 6 - surf.get_width()
            canvas.blit(surf, (right_x, mid - surf.get_height() // 2))
        if referee is not None:
            # the command sits between the score and the clock; on a narrow frame it is cut off, not overlapped
            surf = self._text(referee.command.name, (255, 255, 255))
            room = min(surf.get_width(), right_x - 10 - x)
            if room > 0:
                canvas.blit(surf, (x, mid - surf.get_height() // 2), (0, 0, room, surf.get_height()))

    # ------------------------------------------------------------------ teardown

    def close(self) -> None:
        """Close the window if ``"human"`` mode opened one. Safe to call more than once."""
        if self._closed:
            return
        self._closed = True
        if self._window is not None:
            self._window = None
            self._pg.display.quit()

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
