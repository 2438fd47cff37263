description: "ours-open-world-enclosed whose next landmark g keeps its time while the robot drives to a viewpoint facing g's walls, up to twice that time (control.subgoal_budget_spares_approach): at procedural-b from start 0, seed 1, -sought's g 潮梨仔 was passed over on time at 685 s with the robot 10 m from the viewpoint on its sign's facade, the budget spent on frontiers before that facade was mapped, and again at 1142 s, 11 s before its sign was read on the way (trajectory.json goals and the log's 'passing over' lines); not measured yet on the suite"
paper: beyond the paper (ours-open-world-enclosed whose time for g does not end on the way to look at g's walls)
extends: ours-open-world-enclosed
set:
  - "control.subgoal_budget_spares_approach=true"
