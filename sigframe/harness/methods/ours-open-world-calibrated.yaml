description: "ours-open-world-reroute whose alignment knows that a distorted venue map is looser far from the landmarks found: the standard deviation of a predicted place gains 0.2 m per metre from the nearest of them (aligner distortion_per_m 0.2, about calibrated on the suite by benchmarks/alignment_calibration.py, where the filter alone is 2.8x too sure), which weighs Eq. 3 toward information gain near a loose g, and g is retired by its seen place only while placed to within 10 m (run.subgoal_retire_max_std_m): at Grand'Place places 15-30 m off were retired after a look 5 m round them"
paper: beyond the paper (ours-open-world-reroute with the alignment's uncertainty calibrated)
extends: ours-open-world-reroute
set:
  - "aligner.params.distortion_per_m=0.2"
  - "run.subgoal_retire_max_std_m=10"
