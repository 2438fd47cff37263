description: "ours-open-world with Eq. 3's direction toward g as the paper measures it, as the crow flies (the cosine), instead of along the map as known"
paper: beyond the paper (the ablation of ours-open-world's geodesic direction)
extends: ours-open-world
set: [planner.params.direction=straight]
