"""Writing rendered frames to GIF or MP4 files.

GIFs are written with imageio's pillow plugin (always available with pillow); MP4s need imageio's ffmpeg
plugin, which comes with the ``imageio-ffmpeg`` package.
"""

from __future__ import annotations

import importlib.util
import os
import pathlib
from collections.abc import Sequence

import numpy as np

__all__ = ["SUPPORTED_SUFFIXES", "VideoRecorder", "write_video"]

SUPPORTED_SUFFIXES = (".gif", ".mp4")


def _check_suffix(path: pathlib.Path) -> str:
    """The lower-case suffix of ``path``, if supported.

    Raises:
        ValueError: for an unsupported suffix (the message names the supported ones).
    """
    suffix = path.suffix.lower()
    if suffix not in SUPPORTED_SUFFIXES:
        raise ValueError(
            f"unsupported video file suffix {path.suffix or '(none)'!r} in {str(path)!r}; "
            f"supported: {', '.join(SUPPORTED_SUFFIXES)}"
        )
    return suffix


def _check_fps(fps: float) -> float:
    fps = float(fps)
    if not (np.isfinite(fps) and fps > 0):
        raise ValueError(f"fps must be a finite number > 0, got {fps!r}")
    return fps


def _stack_frames(frames: Sequence[np.ndarray]) -> np.ndarray:
    """Frames as one (T, H, W, 3) uint8 array; 2-D (grey) frames are expanded to RGB.

    Raises:
        ValueError: for no frames, a non-uint8 frame, a frame of the wrong shape, or frames of differing
            sizes.
    """
    if len(frames) == 0:
        raise ValueError("no frames to write")
    out: list[np.ndarray] = []
    for i, frame in enumerate(frames):
        a = np.asarray(frame)
        if a.dtype != np.uint8:
            raise ValueError(f"frame {i} has dtype {a.dtype}; expected uint8 RGB")
        if a.ndim == 2:
            a = np.repeat(a[:, :, None], 3, axis=2)
        if a.ndim != 3 or a.shape[2] != 3 or a.shape[0] == 0 or a.shape[1] == 0:
            raise ValueError(f"frame {i} has shape {a.shape}; expected (H, W, 3)")
        if out and a.shape != out[0].shape:
            raise ValueError(f"frame {i} has shape {a.shape}, but frame 0 has {out[0].shape}")
        out.append(a)
    return np.stack(out, axis=0)


def write_video(frames: Sequence[np.ndarray], path: str | os.PathLike, fps: float = 10.0) -> pathlib.Path:
    """Write frames to a ``.gif`` or ``.mp4`` file.

    A GIF loops forever and shows each frame for ``1000 / fps`` ms (GIF stores centiseconds, so the delay
    is rounded down to 10 ms steps). Pillow merges consecutive identical frames into one frame with the
    summed delay, so a GIF of a static scene can hold fewer frames than were given; the playing time is
    unchanged. MP4 frames of odd width or height are padded by one edge pixel (H.264 needs even sizes).

    Args:
        frames: (H, W, 3) uint8 RGB frames (or (H, W) grey), all the same size, e.g. from
            :meth:`FieldRenderer.draw`.
        path: Output file; its suffix (``.gif`` or ``.mp4``, any case) picks the format. Parent directories
            are created.
        fps: Frames per second (Hz) of the video.

    Returns:
        The path written.

    Raises:
        ValueError: for an unsupported suffix, no frames, bad frames or a non-positive fps.
        RuntimeError: for ``.mp4`` when imageio's ffmpeg plugin (``imageio-ffmpeg``) is not installed.
    """
    path = pathlib.Path(path)
    suffix = _check_suffix(path)
    fps = _check_fps(fps)
    video = _stack_frames(frames)
    if suffix == ".mp4" and importlib.util.find_spec("imageio_ffmpeg") is None:
        raise RuntimeError(
            f"writing {str(path)!r} needs imageio's ffmpeg plugin: `pip install imageio-ffmpeg` "
            "(or write a .gif instead)"
        )
    path.parent.mkdir(parents=True, exist_ok=True)

    if suffix == ".gif":
        import imageio.v3 as iio

        iio.imwrite(path, video, plugin="pillow", extension=".gif", is_batch=True, duration=1000.0 / fps, loop=0)
        return path

    import imageio.v2 as iio2

    _, h, w, _ = video.shape
    if h % 2 or w % 2:
        video = np.pad(video, ((0, 0), (0, h % 2), (0, w % 2), (0, 0)), mode="edge")
    writer = iio2.get_writer(
        str(path), format="FFMPEG", mode="I", fps=fps, codec="libx264", pixelformat="yuv420p", macro_block_size=1
    )
    try:
        for frame in video:
            writer.append_data(frame)
    finally:
        writer.close()
    return path


class VideoRecorder:
    """Collects frames (keeping every ``every``-th) and writes them as one video.

    The first frame given is always kept. For real-time playback of frames produced at ``F`` Hz, use
    ``fps = F / every``.

    Args:
        path: Output file (``.gif`` or ``.mp4``); checked now, written by :meth:`save`.
        fps: Frames per second (Hz) of the saved video.
        every: Keep one frame in ``every`` (>= 1).

    Raises:
        ValueError: for an unsupported suffix, a non-positive fps or ``every < 1``.
    """

    def __init__(self, path: str | os.PathLike, fps: float = 10.0, every: int = 1) -> None:
        self.path = pathlib.Path(path)
        _check_suffix(self.path)
        self.fps = _check_fps(fps)
        if int(every) != every or every < 1:
            raise ValueError(f"every must be an integer >= 1, got {every!r}")
        self.every = int(every)
        self.frames: list[np.ndarray] = []
        self._seen = 0

    def add(self, frame: np.ndarray) -> None:
        """Offer one frame ((H, W, 3) uint8); it is copied and kept if it is an ``every``-th one."""
        if self._seen % self.every == 0:
            self.frames.append(np.array(frame, copy=True))
        self._seen += 1

    def __len__(self) -> int:
        """Number of frames kept so far."""
        return len(self.frames)

    @property
    def frames_offered(self) -> int:
        """Number of frames given to :meth:`add` so far, kept or not."""
        return self._seen

    def clear(self) -> None:
        """Drop all kept frames and restart the ``every`` count."""
        self.frames.clear()
        self._seen = 0

    def save(self) -> pathlib.Path:
        """Write the kept frames to ``path`` with :func:`write_video`.

        Returns:
            The path written.

        Raises:
            ValueError: when no frame has been kept.
        """
        return write_video(self.frames, self.path, fps=self.fps)
