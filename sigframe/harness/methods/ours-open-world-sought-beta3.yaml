description: "ours-open-world-sought with beta = 3 (Table IV's ablation on the line's method). Measured (2026-12-23, simulated; the open-world scene2 mall, start 0, seeds 0-2; make open-world-table4): 8.67 +/- 0.58 of 9 as at beta 9, 78.2 +/- 30.2 s a sign (beta 9: 85.2 +/- 26.5), 9.0% of the goals viewpoints (beta 9: 10.6%) (docs/open-world-log.md, 'Table IV on -sought')"
paper: Table IV, beta = 3, on ours-open-world-sought
extends: ours-open-world-sought
set: [planner.params.beta=3]
