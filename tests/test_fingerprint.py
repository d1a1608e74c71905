"""The action fingerprint (``ssl-soccer fingerprint``): same seed, same digest; anything that plays
differently, another digest."""

from __future__ import annotations

import pytest

from experiments.cli import main
from experiments.fingerprint import action_fingerprint


def test_same_seed_same_digest_other_seed_or_team_other_digest() -> None:
    first = action_fingerprint("scripted", "ballchaser", seconds=1.0, seed=3)
    assert len(first) == 16 and int(first, 16) >= 0
    assert action_fingerprint("scripted", "ballchaser", seconds=1.0, seed=3) == first
    assert action_fingerprint("scripted", "ballchaser", seconds=1.0, seed=4) != first
    assert action_fingerprint("ballchaser", "scripted", seconds=1.0, seed=3) != first


def test_playbook_fingerprint_is_reproducible_from_the_cli(capsys) -> None:
    assert main(["fingerprint", "--blue", "playbook", "--yellow", "scripted", "--seconds", "1"]) == 0
    printed = capsys.readouterr().out.strip()
    assert printed == action_fingerprint("playbook", "scripted", seconds=1.0)


def test_bad_duration_is_refused() -> None:
    with pytest.raises(ValueError, match="seconds"):
        action_fingerprint("scripted", "ballchaser", seconds=0)
