description: "ours-open-world-centred whose alignment models the venue map's bend (aligner bend_std_fraction 0.1: a Gaussian process over the landmarks' residuals, prior std a tenth of the venue's extent, correlation length a quarter of it): g's place is bent as the landmarks near it are, and a landmark is judged false against the map as bent where it is, tightly beside the landmarks found and loosely far from them, each one judged again against all the others; at Grand'Place k9 from start 0, seed 1, -budget dropped Celio Club, read 100 m from every other landmark found and 26.6 m from where the four before it put it, three times; on the eight trials of 2026-12-20 its predicted places are calibrated (median error/std 0.99, 91% within 2 std; benchmarks/alignment_calibration.py)"
paper: beyond the paper (ours-open-world-centred with a Gaussian-process model of the venue map's bend)
extends: ours-open-world-centred
set:
  - "aligner.params.bend_std_fraction=0.1"
