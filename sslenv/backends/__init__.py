"""Backends the agent talks to instead of the embedded simulator.

Submodules (import them directly, nothing is loaded here, so optional dependencies stay optional):

- :mod:`sslenv.backends.radio` — :class:`~sslenv.backends.radio.RadioLink`, the host driver of the radio base
  station on a serial port (needs pyserial: ``pip install 'ssl-soccer[hardware]'``).
- :mod:`sslenv.backends.robot_decoder` — :class:`~sslenv.backends.robot_decoder.RobotRadioDecoder`, the
  robot-side reference decoder of the radio protocol (pure Python).
"""
