description: "ours-open-world-budget whose paths keep to the middle of passages (path planner astar clearance_m 2.5: a cell nearer a wall than the robot's radius plus 2.5 m costs up to 3x more): the shortest path runs along a corridor's wall, and at Grand'Place k9 from start 1 the robot drove up Shampoo's corridor 0.5 m from the wall its sign hangs on, and Shampoo was in view only edge-on (83 deg, in seeds 1 and 2); from the middle a 70 deg camera sees a side wall's signs 55-60 deg off their normal, which the facade-rectified views read"
paper: beyond the paper (ours-open-world-budget with paths down the middle of passages, as ROS costmaps' inflation layer)
extends: ours-open-world-budget
set:
  - "path_planner.params.clearance_m=2.5"
