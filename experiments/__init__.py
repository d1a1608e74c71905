"""Orchestration and reporting: matches, benchmarks and the ``ssl-soccer`` command line.

Importing it registers the teams of the layers above ``sslenv`` by name (lazily: nothing is imported until a
team is built).
"""

from sslenv.policies import register_team

register_team("formation", "playbook_agent.formation:FormationTeam")
register_team("playbook", "playbook_agent.team:PlaybookTeam")
register_team("playbook-model", "playbook_agent.team:ModelPlaybookTeam")
register_team("playbook-point", "playbook_agent.team:PointPlaybookTeam")

import experiments.opponents  # noqa: E402,F401  (registers the fixed-strategy opponents of issue 7)
from learners.policy import register_rl_teams  # noqa: E402  (rl:, tuned: and bandit: team names)

register_rl_teams()
