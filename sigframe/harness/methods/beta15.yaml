description: "Ablation of the exploration-exploitation balance: beta = 15 (ours is beta = 9)"
paper: Table IV
set: [planner.params.beta=15]
