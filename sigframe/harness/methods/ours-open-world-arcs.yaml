description: "ours-open-world-walls whose spotter reads arched text along its arc: a box whose text kernel bends, or a chain of boxes that continue one another, is straightened along a few arcs and read again, keeping the most confident reading (spotter arc_regions 3), and the detector scores a box inside the text's contour, not its bounding rectangle, so an arched name is not dropped for the empty middle of its box (det_score_mode slow)"
paper: beyond the paper (ours-open-world-walls with curved text detected and read straightened)
extends: ours-open-world-walls
set:
  - "spotter.params.arc_regions=3"
  - "spotter.params.det_score_mode=slow"
