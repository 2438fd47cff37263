description: "ours-open-world-rectified that places a text region only where at least half of the inner half of its box has depth (fusion min_depth_share 0.5): a sign beyond the depth sensor's 20 m has no depth of its own, and the few valid depths in its box are of nearer things. At the scene2 mall from start 1, 泰潮 was read from 28 m and placed 22 m out, 3.5 m from another shop's sign, and counted found there"
paper: beyond the paper (ours-open-world-rectified placing only regions with depth of their own)
extends: ours-open-world-rectified
set:
  - "fusion.params.min_depth_share=0.5"
