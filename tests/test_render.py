"""Tests for sslenv.render: the pygame field renderer and GIF/MP4 writing."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import importlib.util
import math
import subprocess
import sys
import time
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

from sslenv.field import get_field
from sslenv.render import FieldRenderer, VideoRecorder, write_video
from sslenv.render.renderer import BALL, BLUE, CARPET, YELLOW
from sslenv.robots import diffbot, omnibot, team_specs
from sslenv.types import RefereeCommand, RefereeState, Stage

PRESETS = ("cmdragons2002", "division_b", "division_a")


def _renderer(preset: str = "cmdragons2002", n_per_team: int = 3, **kwargs: object) -> FieldRenderer:
    specs = team_specs("omni", n_per_team) + team_specs("omni", n_per_team)
    return FieldRenderer(get_field(preset), specs, n_per_team, **kwargs)  # type: ignore[arg-type]


def _far_robots(n: int) -> np.ndarray:
    """Robots parked in a row near the -y touch line, away from what a test looks at."""
    robots = np.zeros((n, 3))
    robots[:, 0] = np.linspace(-0.9, 0.9, n)
    robots[:, 1] = -0.95
    return robots


def _close(a: np.ndarray, color: tuple[int, int, int], tol: int = 12) -> bool:
    return bool(np.all(np.abs(a.astype(int) - np.array(color)) <= tol))


def _disc_fraction(img: np.ndarray, center: tuple[int, int], r: int, color: tuple[int, int, int]) -> float:
    """Fraction of the pixels within radius r of center (col, row) that are close to color."""
    cx, cy = center
    rows, cols = np.mgrid[0 : img.shape[0], 0 : img.shape[1]]
    mask = (cols - cx) ** 2 + (rows - cy) ** 2 <= r * r
    pixels = img[mask].astype(int)
    return float(np.mean(np.all(np.abs(pixels - np.array(color)) <= 12, axis=1)))


def test_import_does_not_import_pygame() -> None:
    code = "import sys, sslenv.render; print('pygame' in sys.modules)"
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize("preset", PRESETS)
def test_draw_shape_and_dtype(preset: str) -> None:
    field = get_field(preset)
    r = _renderer(preset, 4, width_px=640)
    img = r.draw(_far_robots(8), np.array([0.0, 0.0]))
    assert img.dtype == np.uint8
    assert img.shape == (r.height, 640, 3)
    extent_x = max(field.boundary_half_length, field.half_length + field.goal_depth)
    aspect = field.boundary_half_width / extent_x
    field_h = img.shape[0] - 28
    assert abs(field_h - 16 - aspect * (640 - 16)) <= 2
    # the centre of the field is carpet, the status bar is dark
    cx, cy = r.to_pixel(0.3, 0.3)
    assert _close(img[cy, cx], CARPET)
    assert img[:28].mean() < 80
    r.close()


def test_to_pixel_mapping() -> None:
    r = _renderer()
    f = r.field
    x0, y0 = r.to_pixel(0.0, 0.0)
    assert abs(x0 - r.width / 2) <= 1
    xr, _ = r.to_pixel(f.half_length, 0.0)
    _, yt = r.to_pixel(0.0, f.half_width)
    assert xr > x0 and yt < y0  # +x to the right, +y up
    assert abs((xr - x0) - f.half_length * r.scale) <= 1
    assert abs((y0 - yt) - f.half_width * r.scale) <= 1
    # the whole boundary and both goals are inside the image, below the status bar
    for x, y in ((-f.half_length - f.goal_depth, f.boundary_half_width), (f.half_length + f.goal_depth, -f.half_width)):
        px, py = r.to_pixel(x, y)
        assert 0 <= px < r.width and 28 <= py < r.height


@pytest.mark.parametrize("preset", PRESETS)
def test_ball_is_orange_where_expected(preset: str) -> None:
    r = _renderer(preset)
    ball = np.array([0.37, -0.21, 0.0])
    img = r.draw(_far_robots(6) * [1, -1, 1], ball)
    px, py = r.to_pixel(0.37, -0.21)
    assert _close(img[py, px], BALL)
    assert _close(img[py, px + 1], BALL) and _close(img[py - 1, px], BALL)  # at least 3 px wide
    # no orange elsewhere: move the ball and the old place is carpet
    img2 = r.draw(_far_robots(6) * [1, -1, 1], np.array([-0.5, 0.5]))
    assert _close(img2[py, px], CARPET)
    qx, qy = r.to_pixel(-0.5, 0.5)
    assert _close(img2[qy, qx], BALL)


def test_robot_colours_at_their_positions() -> None:
    r = _renderer(n_per_team=2)
    robots = np.array([[-0.6, 0.4, 0.0], [-0.6, -0.4, 1.0], [0.6, 0.4, math.pi], [0.6, -0.4, -1.0]])
    img = r.draw(robots, np.array([0.0, 0.0]))
    r_px = round(omnibot().radius * r.scale)
    for i, color in enumerate((BLUE, BLUE, YELLOW, YELLOW)):
        center = r.to_pixel(robots[i, 0], robots[i, 1])
        # most of the body is the team colour (the kicker segment and the id label cover the rest)
        assert _disc_fraction(img, center, r_px - 1, color) > 0.5
        other = YELLOW if color == BLUE else BLUE
        assert _disc_fraction(img, center, r_px - 1, other) == 0.0
    # heading: the kicker side (toward +x for robot 0) is dark, the back is blue
    cx, cy = r.to_pixel(-0.6, 0.4)
    assert img[cy, cx + r_px - 2].max() < 60
    assert _close(img[cy, cx - r_px + 3], BLUE)
    # the carpet between the robots has neither colour
    gx, gy = r.to_pixel(0.3, 0.4)
    assert _close(img[gy, gx], CARPET)


def test_unseen_robot_drawn_faded_and_diffbot_marked() -> None:
    field = get_field("cmdragons2002")
    specs = (omnibot(), diffbot(), omnibot(), omnibot())
    r = FieldRenderer(field, specs, 2)
    robots = np.array([[-0.6, 0.4, 0.0], [-0.6, -0.4, 0.0], [0.6, 0.4, 0.0], [0.6, -0.4, 0.0]])
    seen = np.array([True, True, False, True])
    img = r.draw(robots, np.array([0.0, 0.0]), robot_seen=seen)
    r_px = round(omnibot().radius * r.scale)
    assert _disc_fraction(img, r.to_pixel(0.6, 0.4), r_px - 3, YELLOW) < 0.1  # faded fill
    assert _disc_fraction(img, r.to_pixel(0.6, -0.4), r_px - 3, YELLOW) > 0.5

    # the diffbot's square marker adds dark pixels at the back half of the body, the omnibot has none there
    def dark_back(x: float, y: float) -> int:
        cx, cy = r.to_pixel(x, y)
        patch = img[cy - r_px + 2 : cy + r_px - 1, cx - r_px + 2 : cx - r_px // 3]
        return int(np.sum(patch.max(axis=2) < 80))

    assert dark_back(-0.6, -0.4) > 5
    assert dark_back(-0.6, 0.4) == 0
    with pytest.raises(ValueError):
        r.draw(robots, np.array([0.0, 0.0]), robot_seen=np.array([True]))
    with pytest.raises(ValueError):
        r.draw(robots[:3], np.array([0.0, 0.0]))


def test_status_bar_changes_with_referee_and_time() -> None:
    r = _renderer()
    robots, ball = _far_robots(6), np.array([0.0, 0.0])
    plain = r.draw(robots, ball)[:28]
    ref = RefereeState(command=RefereeCommand.STOP, stage=Stage.NORMAL_FIRST_HALF, stage_time_left=125.0)
    with_ref = r.draw(robots, ball, referee=ref)[:28]
    scored = r.draw(
        robots,
        ball,
        referee=RefereeState(
            command=RefereeCommand.STOP, stage=Stage.NORMAL_FIRST_HALF, stage_time_left=125.0, score_blue=3
        ),
    )[:28]
    timed = r.draw(robots, ball, referee=ref, time_s=42.0)[:28]
    assert not np.array_equal(plain, with_ref)
    assert not np.array_equal(with_ref, scored)
    assert not np.array_equal(with_ref, timed)
    # text is drawn: bright pixels in the bar
    assert (with_ref.max(axis=2) > 200).sum() > 200


def test_human_mode_and_close_twice() -> None:
    r = _renderer(mode="human")
    img = r.draw(_far_robots(6), np.array([0.1, 0.1]), time_s=1.0)
    assert img.shape == (r.height, r.width, 3) and img.dtype == np.uint8
    r.close()
    r.close()
    with pytest.raises(RuntimeError):
        r.draw(_far_robots(6), np.array([0.1, 0.1]))


def test_bad_mode() -> None:
    with pytest.raises(ValueError, match="mode"):
        _renderer(mode="ascii")


def test_write_gif_roundtrip(tmp_path: Path) -> None:
    r = _renderer(width_px=240)
    frames = [r.draw(_far_robots(6), np.array([-0.8 + 0.2 * k, 0.0])) for k in range(7)]
    out = write_video(frames, tmp_path / "sub" / "dir" / "clip.gif", fps=20)
    assert out == tmp_path / "sub" / "dir" / "clip.gif" and out.is_file()
    back = iio.imread(out, index=None)
    assert back.shape[0] == 7
    assert back.shape[1:3] == frames[0].shape[:2]
    # colours survive quantisation: the ball of frame 3 is orange
    px, py = r.to_pixel(-0.8 + 0.6, 0.0)
    assert np.all(np.abs(back[3, py, px, :3].astype(int) - np.array(BALL)) < 40)
    from PIL import Image

    with Image.open(out) as im:
        assert im.info["duration"] == 50
        assert im.info.get("loop") == 0


def test_write_video_errors(tmp_path: Path) -> None:
    frame = np.zeros((8, 10, 3), np.uint8)
    with pytest.raises(ValueError, match=r"\.gif.*\.mp4"):
        write_video([frame], tmp_path / "clip.avi")
    with pytest.raises(ValueError, match="no frames"):
        write_video([], tmp_path / "clip.gif")
    with pytest.raises(ValueError):
        write_video([frame, np.zeros((9, 10, 3), np.uint8)], tmp_path / "clip.gif")
    with pytest.raises(ValueError):
        write_video([frame.astype(float)], tmp_path / "clip.gif")
    with pytest.raises(ValueError):
        VideoRecorder(tmp_path / "clip.webm")
    assert not list(tmp_path.iterdir())


def test_write_mp4(tmp_path: Path) -> None:
    frames = [np.full((9, 11, 3), 20 * k, np.uint8) for k in range(5)]
    if importlib.util.find_spec("imageio_ffmpeg") is None:
        with pytest.raises(RuntimeError, match="imageio-ffmpeg"):
            write_video(frames, tmp_path / "clip.mp4")
    else:
        out = write_video(frames, tmp_path / "clip.mp4", fps=5)
        assert out.stat().st_size > 0


@pytest.mark.parametrize("n", [1, 2, 3, 7, 9, 10])
def test_video_recorder_every(tmp_path: Path, n: int) -> None:
    rec = VideoRecorder(tmp_path / "rec.gif", fps=10, every=3)
    for k in range(n):
        rec.add(np.full((6, 8, 3), 25 * k, np.uint8))
    assert len(rec) == math.ceil(n / 3)
    assert [int(f[0, 0, 0]) for f in rec.frames] == [25 * k for k in range(0, n, 3)]
    out = rec.save()
    assert iio.imread(out, index=None).shape[0] == len(rec)


def test_video_recorder_copies_frames_and_rejects_bad_every(tmp_path: Path) -> None:
    rec = VideoRecorder(tmp_path / "rec.gif")
    buf = np.zeros((4, 4, 3), np.uint8)
    rec.add(buf)
    buf[:] = 255
    assert rec.frames[0].max() == 0
    with pytest.raises(ValueError):
        VideoRecorder(tmp_path / "rec.gif", every=0)
    with pytest.raises(ValueError, match="no frames"):
        VideoRecorder(tmp_path / "empty.gif").save()


def test_draw_speed() -> None:
    field = get_field("division_b")
    specs = team_specs("mixed", 6) + team_specs("omni", 6)
    r = FieldRenderer(field, specs, 6, width_px=720)
    rng = np.random.default_rng(0)
    robots = np.column_stack([rng.uniform(-4, 4, 12), rng.uniform(-2.8, 2.8, 12), rng.uniform(-3, 3, 12)])
    ref = RefereeState(command=RefereeCommand.NORMAL_START, stage=Stage.NORMAL_SECOND_HALF, stage_time_left=200.0)
    r.draw(robots, np.zeros(2), ref, 0.0)  # warm-up
    t0 = time.perf_counter()
    for k in range(200):
        robots[:, 2] += 0.05
        r.draw(robots, np.array([0.01 * k, 0.0]), ref, 0.016 * k)
    assert time.perf_counter() - t0 < 1.0


@pytest.mark.parametrize("width", [721, 333])
def test_frame_matches_surface_for_odd_widths(width: int) -> None:
    import pygame

    r = _renderer("division_b", width_px=width)
    img = r.draw(_far_robots(6), np.array([0.2, 0.2]), time_s=3.0)
    ref = np.frombuffer(pygame.image.tobytes(r._canvas, "RGB"), np.uint8).reshape(r.height, width, 3)
    assert img.shape == (r.height, width, 3)
    assert np.array_equal(img, ref)
    img[:] = 0  # the returned frame is writable and independent of the renderer
    assert r.draw(_far_robots(6), np.array([0.2, 0.2]), time_s=3.0).max() > 0


def test_headless_human_mode_selects_dummy_driver() -> None:
    code = (
        "import os, numpy as np\n"
        "from sslenv.field import get_field\n"
        "from sslenv.robots import team_specs\n"
        "from sslenv.render import FieldRenderer\n"
        "r = FieldRenderer(get_field('cmdragons2002'), team_specs('omni', 2), 1, width_px=200, mode='human')\n"
        "img = r.draw(np.zeros((2, 3)), np.zeros(2))\n"
        "r.close(); r.close()\n"
        "print(os.environ.get('SDL_VIDEODRIVER'), img.shape[1])\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER")}
    env["PYTHONPATH"] = str(Path(__file__).resolve().parents[1])
    out = subprocess.run([sys.executable, "-c", code], check=False, capture_output=True, text=True, env=env, timeout=60)
    assert out.returncode == 0, out.stderr
    if sys.platform.startswith("linux"):
        assert out.stdout.split() == ["dummy", "200"]
