# Example playbook: files with weights, then a weight set by play name.
include table1.play
2 examples.play
0.5 Naive Offense
