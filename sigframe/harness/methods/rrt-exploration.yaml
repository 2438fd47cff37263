description: "The paper's baseline (Umari & Mukhopadhyay): gain-driven frontiers, no venue map, no viewpoints; same signage understanding"
paper: Table III, "RRT exploration"
set: [planner.name=rrt-exploration]
