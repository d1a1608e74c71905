"""Wire protocols spoken by the backends.

Submodules (import them directly, nothing is loaded here):

- :mod:`sslenv.protocols.radio` — the radio base station serial protocol (COBS framing, CRC-16, command
  batches, robot feedback); pure Python, specified byte by byte in ``docs/radio_protocol.md``.
"""
