"""The CMDragons'02 team: tracking, Go2Point, Nav2Point (ERRT), tactics, plays, executor and selector.

Built in later issues; this package imports only ``sslenv``.
"""
