# The leaning, turned square tube (isac-smc lean-world --object tube; sim/objects/tube.py):
# loaded over diagrams/lean_world.yaml (its teaching jig and leaning draws), names only
# what changes. Every trial draws the tube's turn, uniform over its symmetry: on the
# jig the teacher's setting (a label's source), in an autonomous trial hidden.
object: !Tube
  turn_drawn: true
