"""Generated protobuf modules of the league protocols (do not edit; see ``sslenv.protocols.generate``)."""
