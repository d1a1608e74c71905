# The default playbook: every shipped play, weight 1 unless set below (weights adapt during a game).
include table1.play
include offense/attack.play
include offense/corners.play
include defense/defend.play
include defense/modelled.play
include offense/modelled.play
# offense/disrupt.play (the Disrupt plays) is left out: 50 games against left-attack with them scored 99 goals
# against 129 without (paired -0.84 goals per game, p = 0.03; README, issue 7)
# defense/swarm.play (Swarm Defense, Swarm Outlet) is left out: against the swarm opponent they did no better
# than the general plays (see its header; README, issue 7)
include set_pieces/restarts.play
