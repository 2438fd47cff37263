description: "ours-open-world-lookout whose next landmark is the first of the shortest route from the last one found over those not found yet, planned again as they are found (route replan): a robot that enters the offline route midway no longer finishes one end of it and then crosses the mall to the other"
paper: beyond the paper (ours-open-world-lookout with the landmark route planned again from each landmark found)
extends: ours-open-world-lookout
set:
  - "route.params.replan=true"
