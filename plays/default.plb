# The default playbook: every shipped play, weight 1 unless set below (weights adapt during a game).
include table1.play
include offense/attack.play
include offense/corners.play
include defense/defend.play
include defense/modelled.play
include offense/modelled.play
include set_pieces/restarts.play
