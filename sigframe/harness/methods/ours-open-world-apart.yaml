description: "ours-open-world-whole that keeps neighbouring signs apart in the 3D text bank: a region joins an instance, and two instances merge, only if their confident readings agree (fusion text_agree_min 0.5, readings of confidence 0.9 or more). Eq. 2's feature and distance tests pass for two shops' signs side by side on a facade: at the scene1 mall from start 1, a confident 梨满園 read on its own sign from 20 m joined the neighbouring Kite Bookstore's instance, 梨满園 was taken there at 22 s and the search ended with it unfound"
paper: beyond the paper (ours-open-world-whole with Eq. 2 also testing the readings)
extends: ours-open-world-whole
set:
  - "fusion.params.text_agree_min=0.5"
