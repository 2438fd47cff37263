description: "ours-open-world that looks at walls head-on before it stops: a wall counts as seen only from within 50 deg of its normal (a sign passed edge-on was not read, so g is not retired for it), and once no frontier is left every stretch of wall beside free space not seen so gets a viewpoint facing it; the search ends explored only when those are done"
paper: beyond the paper (ours-open-world with facade viewpoints at the end of exploration)
extends: ours-open-world
set:
  - "control.read_max_incidence_deg=50"
  - "run.facade_viewpoint_score=0.2"
