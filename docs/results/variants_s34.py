"""s34 pilots against the swarm (docs/results/pilots_opponent_model_s34_swarm_seeds1540-1639.json): one arm of
the opponent-model benchmark for a variant book, run from a worktree of e71fce6 as

    python variants_s34.py playbook-model:BOOK/default.plb swarm 50 SEED OUT.json    (SEED 1540 and 1590)

(the runner is variants_s33.py's, which this file calls)

where BOOK is a copy of plays/ with one edit (the model's team plays the plays written for a finding
first, so the new plays take over wherever they apply):

* book_nb: offense/attack.play, Build Up From The Back: APPLICABLE offense our-side
  -> APPLICABLE offense our-side !opp_swarms_ball
* book_sc: defense/modelled.play gains the play
      PLAY Swarm Clear
      APPLICABLE offense our-side opp_swarms_ball
      DONE success their-side
      DONE failure !offense
      TIMEOUT 8
      ROLE 1 clear
      ROLE 2 block 300 700 1
      ROLE 3 position for loose ball { C { A 600 0 } 500 }
      ROLE 4 block 300 700 -1
* book_sh: defense/modelled.play gains the play
      PLAY Swarm Hold
      APPLICABLE offense opp_swarms_ball {ball_x_lt -600}
      DONE success {ball_x_gt -300}
      DONE failure !offense
      TIMEOUT 10
      OROLE 1 best_shot
      OROLE 2 closest_to_shot
      ROLE 1 active def
      ROLE 2 block 300 700 1
      ROLE 3 mark 1 shot
      ROLE 4 mark 2 our-goal
* book_sch: book_sc with ROLE 1 clear hurry (needs a58a51d or later, where `clear` takes the mode)
"""

import os
import runpy

if __name__ == "__main__":
    runpy.run_path(os.path.join(os.path.dirname(os.path.abspath(__file__)), "variants_s33.py"), run_name="__main__")
