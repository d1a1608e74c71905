"""Orchestration and reporting: matches, benchmarks and the ``ssl-soccer`` command line.

Importing it registers the teams of the layers above ``sslenv`` by name (lazily: nothing is imported until a
team is built).
"""

from playbook_agent import register_playbook_teams
from sslenv.policies import register_team

register_team("formation", "playbook_agent.formation:FormationTeam")
register_playbook_teams()  # playbook, playbook-model, playbook-point and NAME:my/book.plb

import experiments.opponents  # noqa: E402,F401  (registers the fixed-strategy opponents of issue 7)
from learners.policy import register_rl_teams  # noqa: E402  (rl:, tuned: and bandit: team names)

register_rl_teams()
