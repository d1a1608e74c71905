"""Rendering: top-down frames of a match (pygame) and GIF/MP4 writing.

Importing this package does not import pygame; it is imported when a :class:`FieldRenderer` is created.
"""

from __future__ import annotations

from sslenv.render.renderer import FieldRenderer
from sslenv.render.video import VideoRecorder, write_video

__all__ = ["FieldRenderer", "VideoRecorder", "write_video"]
