"""s38 pilot P1 (docs/benchmarks.md, thirty-eighth session): the shipped playbook with the field robots' reflex
kick armed (DefenseConfig.field_reflex_kick, off by default): a positioning robot (block, mark, defend ...)
facing up-field kicks a ball that reaches its kicker at once. Run from a worktree of 6e9f90a as

    ssl-soccer tournament --blue docs/results/variants_s38.py:ReflexPlaybookTeam --yellow ballchaser \
        --games 80 --minutes 2 --seed 1210 --anatomy --json out.json

This file patches the class-level defence parameters of the process, as that commit required; since f4bc2b6 the
same team is ``PlaybookTeam(context, defense=DefenseConfig(field_reflex_kick=6.5))`` (the kick is capped at the
rules' 4 m/s on the 2002 field)."""

from dataclasses import replace

from playbook_agent import PlaybookTeam
from playbook_agent.tactics import defense

defense._DefenseTactic.config = replace(defense.DEFAULT_CONFIG, field_reflex_kick=6.5)


class ReflexPlaybookTeam(PlaybookTeam):
    pass
