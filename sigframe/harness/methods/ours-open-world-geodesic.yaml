description: "ours-open-world with Eq. 3's direction toward g measured along the map as known (planner.params.direction=geodesic) instead of as the crow flies"
paper: beyond the paper (the geodesic direction of Eq. 3, measured against ours-open-world)
extends: ours-open-world
set: [planner.params.direction=geodesic]
