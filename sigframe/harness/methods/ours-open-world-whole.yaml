description: "ours-open-world-ranged that rejects a landmark's name when the sign reads it whole with more text on the same line (recognizer surplus_max 0.2, as ours-open-world-surplus on the -arcs line): at the scene2 mall from start 1, -calibrated and -rectified both took 楠天 on 楠天軒's sign. The rectified line with both remedies for the false recognitions it still made: a region placed from depth of its own (-ranged) and a name that is the whole of its line (this)"
paper: beyond the paper (ours-open-world-ranged with chain variants of a landmark rejected)
extends: ours-open-world-ranged
set:
  - "recognizer.params.surplus_max=0.2"
