"""The embedded pymunk world: bodies, walls and goals, drive model, ball, kicker and dribbler."""

from sslenv.physics.world import PhysicsWorld, build_walls

__all__ = ["PhysicsWorld", "build_walls"]
