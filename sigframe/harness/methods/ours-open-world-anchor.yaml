description: "ours-open-world-walls where a landmark recognised below 0.55 is tentative (run.anchor_min_score): it does not anchor the venue map's alignment or count as found on the route until a view scores it 0.55, and it gets a viewpoint for that closer look (run.confirm_score); most false recognitions are weak off-map matches, and with two landmarks the fit is exact, so nothing else can judge them"
paper: beyond the paper (ours-open-world-walls with weak recognitions kept from steering g)
extends: ours-open-world-walls
set:
  - "run.anchor_min_score=0.55"
  - "run.confirm_score=0.55"
