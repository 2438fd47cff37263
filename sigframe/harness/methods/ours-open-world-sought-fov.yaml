description: "ours-open-world-sought whose frontiers are scored by the information gain within the camera's FOV, as paper IV-C says of the initial stage (frontier detector gain camera, planner gain_norm_m2 39.4: the changes of ours-open-world-fov, made to -sought): before two landmarks are found this gain alone steers the search, and with the 6 m square round a frontier (the default) the robot went from frontier to frontier within about 40 m of its start at Grand'Place k15, start 0, for 450-500 s before the second landmark (seeds 1 and 2: 508 s and 458 s); with the camera's wedge the second came at 284 s and 245 s, and the two trials found 13 and 13 of 15 against -sought's 12 and 13, 0 false recognitions in all (2026-12-22, simulated; not run elsewhere: README, 'The initial stage: the camera's gain')"
paper: "IV-C's initial stage: 'the frontiers that maximize the information gain within the camera's FOV' (ours-open-world-sought with it)"
extends: ours-open-world-sought
set:
  - "frontier_detector.params.gain=camera"
  - "planner.params.gain_norm_m2=39.4"
