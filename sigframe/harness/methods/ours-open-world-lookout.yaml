description: "ours-open-world-escape that goes and looks at the walls where the next landmark's sign would hang: viewpoints head-on to the unseen walls within 5 m of g's predicted place (run.subgoal_facade_score 0.4), and a place deep in its block (a large shop's) is judged at the facade nearest to it once no frontier leads nearer (control.place_facade_m 25): g held for hundreds of seconds with its sign passed only edge-on, or with its place never seeable, is now looked for there and, not read, retired"
paper: beyond the paper (ours-open-world-escape with g's predicted place looked at head-on, and its facade where the place is deep in a block)
extends: ours-open-world-escape
set:
  - "run.subgoal_facade_score=0.4"
  - "control.place_facade_m=25"
