description: "ours-open-world-onward whose robot, wedged again and again in one place, drives back out along its own track (control.retrace_after_backoffs 3): at Grand'Place k9 from start 0, seed 1, -onward drove into a 1.2 m alcove at 894 s through a neck the map drew 0.1 m off; every path out cut the neck's corner into its wall and every back-off along the open line went back in, and it stayed there until the time limit (111 back-offs, 2 of 9 landmarks)"
paper: beyond the paper (ours-open-world-onward with a wedged robot's retrace along its track)
extends: ours-open-world-onward
set:
  - "control.retrace_after_backoffs=3"
