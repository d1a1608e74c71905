"""Backends the agent talks to instead of the embedded simulator.

Submodules (import them directly, nothing is loaded here, so optional dependencies stay optional):

- :mod:`sslenv.backends.radio` — :class:`~sslenv.backends.radio.RadioLink`, the host driver of the radio base
  station on a serial port (needs pyserial: ``pip install 'ssl-soccer[hardware]'``).
- :mod:`sslenv.backends.robot_decoder` — :class:`~sslenv.backends.robot_decoder.RobotRadioDecoder`, the
  robot-side reference decoder of the radio protocol (pure Python).
- :mod:`sslenv.backends.base` — the :class:`~sslenv.backends.base.Backend` interface (``reset``, ``frames``,
  ``send``, ``advance``), frame assembly and the referee tracker (pure NumPy).
- :mod:`sslenv.backends.sim` — :class:`~sslenv.backends.sim.SimBackend` (the embedded simulator), and (with
  protobuf) :class:`~sslenv.backends.sim.MatchPublisher` and
  :class:`~sslenv.backends.sim.SimulationProtocolServer` (the embedded simulator behind the league's ports).
- :mod:`sslenv.backends.external` — :class:`~sslenv.backends.external.ExternalSimBackend` (grSim or the SSL
  simulation protocol over UDP) and :class:`~sslenv.backends.external.RealWorldBackend` (vision and referee
  multicast in, radio out); needs protobuf.
- :mod:`sslenv.backends.net` — SSL-Vision and referee receivers and publishers, loopback by default; needs
  protobuf.
- :mod:`sslenv.backends.runner` — :class:`~sslenv.backends.runner.TeamRunner`: any team policy on any backend,
  with the environment's observations and action scaling.
"""
