description: "ours-open-world-sought whose frontiers are scored by the information gain within the camera's FOV, as paper IV-C says of the initial stage (frontier detector gain camera, planner gain_norm_m2 39.4: the changes of ours-open-world-fov, made to -sought): before two landmarks are found this gain alone steers the search, and with the 6 m square round a frontier (the default) the robot went from frontier to frontier within about 40 m of its start at Grand'Place k15, start 0, for 450-500 s before the second landmark (seeds 1 and 2). Measured (2026-12-22, simulated): Grand'Place k15 over its six cells 66 of 90 against -confirm's 75 (6 to 13 a trial; 0 false recognitions), Caserne start 0 33 of 33, two Grand'Place k9 cells; no better first stage on this evidence (docs/open-world-log.md, 'The initial stage: the camera's gain')"
paper: "IV-C's initial stage: 'the frontiers that maximize the information gain within the camera's FOV' (ours-open-world-sought with it)"
extends: ours-open-world-sought
set:
  - "frontier_detector.params.gain=camera"
  - "planner.params.gain_norm_m2=39.4"
