"""Wire protocols spoken by the backends.

Submodules (import them directly, nothing is loaded here):

- :mod:`sslenv.protocols.radio` — the radio base station serial protocol (COBS framing, CRC-16, command
  batches, robot feedback); pure Python, specified byte by byte in ``docs/radio_protocol.md``.
- :mod:`sslenv.protocols.league` — codecs between the project's types and the league's protobuf messages
  (SSL-Vision, game-controller referee, grSim, SSL simulation protocol); needs the protobuf runtime.
- ``sslenv/protocols/proto/*.proto`` — the league messages, written for this project from the league's field
  lists; :mod:`sslenv.protocols.gen` is their generated code (``python -m sslenv.protocols.generate``).
"""
