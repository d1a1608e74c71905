"""s33 pilots (docs/results/pilots_opponent_model_s33_seeds1540-1589.json): one arm of the opponent-model
benchmark for a variant book, run from a worktree of 695240d as

    python variants_s33.py playbook-model:BOOK/default.plb OPPONENT 50 1540 OUT.json

where BOOK is a copy of plays/ with these edits:

* book_circ: offense/modelled.play, Circle Rebound Attack: ROLE 1 shoot A -> ROLE 1 shoot past statics
* book_la: offense/modelled.play, Overload Against Statics: ROLE 3 position for loose ball { C { B 600 300 } 350 }
  -> ROLE 3 guard attack side 250
* book_c: both, and defense/modelled.play without the play Guard Their Attack Side
"""

import json
import os
import sys

sys.path.insert(0, os.getcwd())

from experiments.bench_opponent_model import play_series  # noqa: E402

if __name__ == "__main__":
    arm, opp, games, seed, out = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
    record = play_series(arm, opp, games, 2.0, seed)
    print(record["scores"])
    with open(out, "w") as fh:
        json.dump(record, fh)
