"""Shared test settings: under CI, property tests run a fixed, derandomised set of examples, so a submission
is judged on the same cases every time (locally they keep exploring new ones)."""

from __future__ import annotations

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")
