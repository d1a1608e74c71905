"""The velocity check under the planner: it must turn a collision course into a clear one, leave clear
commands alone, and let a robot that is already too close get away."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from playbook_agent.navigation.safety import SafetyConfig, VelocitySafety

R = 0.09


def _ours(safety: VelocitySafety, p, v, u) -> np.ndarray:
    """Our predicted positions (complex, one row per sample time) under velocity ``u`` from ``p``, ``v``."""
    px, py = safety._positions(p[0], p[1], v[0], v[1], np.array([u[0]]), np.array([u[1]]))
    return px[0] + 1j * py[0]


def _closest(safety: VelocitySafety, p, v, u, others, others_v):
    """Closest predicted approach of our motion under velocity u to every other robot (same model)."""
    ours = _ours(safety, p, v, u)
    oz = np.array([complex(*o) for o in others])
    ovz = np.array([complex(*o) for o in others_v])
    theirs = oz[None, :] + ovz[None, :] * safety._t[:, None]
    return float(np.abs(ours[:, None] - theirs).min())


def test_a_clear_command_is_left_alone():
    safety = VelocitySafety(2.0, 3.0, R)
    r = safety.check((0.0, 0.0), (0.5, 0.0), (1.0, 0.0), [(0.0, 1.5)], [(0.0, 0.0)], [R])
    assert not r.changed and r.safe and (r.vx, r.vy) == (1.0, 0.0) and math.isinf(r.time_to_violation)


def test_no_other_robots_is_fine():
    r = VelocitySafety(2.0, 3.0, R).check((0.0, 0.0), (0.0, 0.0), (1.0, 0.5), [], [], [])
    assert not r.changed and (r.vx, r.vy) == (1.0, 0.5)


def test_a_head_on_course_is_replaced_by_a_clear_one():
    safety = VelocitySafety(2.0, 3.0, R)
    p, v, u = (0.0, 0.0), (1.0, 0.0), (1.0, 0.0)
    others, others_v = [(1.2, 0.0)], [(-1.0, 0.0)]
    limit = 2 * R + safety.config.clearance
    assert _closest(safety, p, v, u, others, others_v) < 2 * R  # the request would hit
    r = safety.check(p, v, u, others, others_v, [R])
    assert r.changed and r.safe and 0 < r.time_to_violation <= safety.config.horizon_s
    assert _closest(safety, p, v, (r.vx, r.vy), others, others_v) >= limit - 1e-9


def test_a_robot_already_too_close_gets_away():
    safety = VelocitySafety(2.0, 3.0, R)
    p, v = (0.0, 0.0), (0.0, 0.0)
    others, others_v = [(0.2, 0.0)], [(-0.3, 0.0)]  # inside the clearance and coming at us
    r = safety.check(p, v, (0.0, 0.0), others, others_v, [R])  # asked to stand still
    assert r.changed
    ours = _ours(safety, (0.0, 0.0), (0.0, 0.0), (r.vx, r.vy))
    theirs = 0.2 - 0.3 * safety._t
    assert np.all(np.abs(ours - theirs) > 2 * R)  # never touched


def test_a_forward_only_robot_stays_on_its_heading():
    heading = 0.7
    safety = VelocitySafety(2.0, 2.0, R, forward_only=True)
    r = safety.check(
        (0.0, 0.0),
        (0.0, 0.0),
        (1.0 * math.cos(heading), 1.0 * math.sin(heading)),
        [(0.5 * math.cos(heading), 0.5 * math.sin(heading))],
        [(0.0, 0.0)],
        [R],
        heading=heading,
    )
    assert r.changed
    assert abs(-math.sin(heading) * r.vx + math.cos(heading) * r.vy) < 1e-9  # no sideways component


def test_candidates_that_leave_the_bounds_are_avoided():
    safety = VelocitySafety(2.0, 3.0, R)
    # an opponent comes from +x; the obvious escape -x is a wall 0.1 m behind us
    r = safety.check(
        (0.0, 0.0), (0.0, 0.0), (0.0, 0.0), [(0.5, 0.0)], [(-1.5, 0.0)], [R], bounds=(-0.1, -2.0, 3.0, 2.0)
    )
    end = _ours(safety, (0.0, 0.0), (0.0, 0.0), (r.vx, r.vy))[-1]
    assert -0.1 <= end.real and r.changed


@settings(max_examples=60, deadline=None)
@given(
    st.floats(-1.0, 1.0),
    st.floats(-1.0, 1.0),
    st.floats(-1.5, 1.5),
    st.floats(-1.5, 1.5),
    st.floats(0.5, 1.5),
    st.floats(-1.0, 1.0),
)
def test_a_returned_safe_velocity_is_clear_in_the_model(vx, vy, ux, uy, ox, oy):
    safety = VelocitySafety(2.0, 3.0, R)
    others, others_v = [(ox, oy)], [(-0.8, 0.0)]
    if math.hypot(ox, oy) < 2 * R + safety.config.clearance:
        return
    r = safety.check((0.0, 0.0), (vx, vy), (ux, uy), others, others_v, [R])
    if r.safe:
        assert _closest(safety, (0.0, 0.0), (vx, vy), (r.vx, r.vy), others, others_v) >= 2 * R + 0.05 - 1e-3 - 1e-9


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"horizon_s": 0.0}, "horizon_s"),
        ({"samples": 0}, "samples"),
        ({"clearance": -0.1}, "clearance"),
        ({"directions": 2}, "directions"),
        ({"speeds": (0.5, 1.5)}, "speeds"),
    ],
)
def test_bad_config_is_rejected(kwargs, match):
    with pytest.raises(ValueError, match=match):
        SafetyConfig(**kwargs)


def test_mismatched_inputs_are_rejected():
    with pytest.raises(ValueError, match="must agree"):
        VelocitySafety(2.0, 3.0, R).check((0, 0), (0, 0), (1, 0), [(0.5, 0.0)], [], [R])
    with pytest.raises(ValueError, match="max_accel"):
        VelocitySafety(2.0, 0.0, R)
