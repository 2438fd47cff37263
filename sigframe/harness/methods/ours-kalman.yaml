description: "Ours with the Kalman alignment (similarity with its uncertainty; landmarks it judges false are dropped) instead of MAGSAC++ + LM"
paper: beyond the paper (its alignment, IV-C, with uncertainty)
set: ["aligner={name: kalman}"]
