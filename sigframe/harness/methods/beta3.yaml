description: "Ablation of the exploration-exploitation balance: beta = 3 (ours is beta = 9)"
paper: Table IV
set: [planner.params.beta=3]
