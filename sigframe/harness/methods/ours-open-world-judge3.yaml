description: "ours-open-world-facade whose alignment judges a landmark false once three others agree (not four): a false first landmark misleads the route for one landmark less; and a dropped landmark is still fitted and comes back when three found ones agree with it (run.restore_dropped)"
paper: beyond the paper (ours-open-world-facade with an earlier false-landmark judgement)
extends: ours-open-world-facade
set:
  - "aligner.params.min_agreeing=3"
  - "run.restore_dropped=true"
