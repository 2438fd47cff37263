description: "ours-open-world-walls whose spotter reads arched text along its arc (spotter arc_regions 3): a weak squat box, or a chain of boxes that continue one another, is straightened along a few arcs and read again, keeping the most confident reading; a name set on an arc was read as fragments or misread whole"
paper: beyond the paper (ours-open-world-walls with curved text read straightened)
extends: ours-open-world-walls
set:
  - "spotter.params.arc_regions=3"
