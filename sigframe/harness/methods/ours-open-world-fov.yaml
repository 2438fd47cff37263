description: "ours-open-world-bend whose frontiers are scored by the information gain within the camera's FOV, as paper IV-C says (frontier detector gain camera: the most unknown area a 70.5 deg camera at the frontier would see within 8 m, turned the best way, rays stopped at mapped walls; planner gain_norm_m2 39.4, that whole wedge), not by the unknown area in a 6 m square round it, which counts a shop's unseen inside behind its mapped front as much as a corridor going on: before two landmarks are found this gain alone steers the search, and at Grand'Place k9 the second landmark came at 192-686 s"
paper: "IV-C's initial stage: 'the frontiers that maximize the information gain within the camera's FOV'"
extends: ours-open-world-bend
set:
  - "frontier_detector.params.gain=camera"
  - "planner.params.gain_norm_m2=39.4"
