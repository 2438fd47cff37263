description: "ours-open-world with viewpoints facing the wall at g's predicted place (and, once nothing is left to explore, at every unfound landmark's), s_v 0.5; g retired once looked at from there"
paper: beyond the paper (the venue map exploited like a sign candidate, measured against ours-open-world)
extends: ours-open-world
set: [run.predicted_viewpoint_score=0.5]
