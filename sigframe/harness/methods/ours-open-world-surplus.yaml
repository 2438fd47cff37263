description: "ours-open-world-arcs that rejects a landmark's name when the sign reads it whole with more text on the same line: a sign reading '楠天軒' or 'Ceanno Café Mini' holds the landmark's name and is another shop (recognizer surplus_max 0.2: a fifth of the reading or more beyond the name, a glyph read twice not counted)"
paper: beyond the paper (ours-open-world-arcs with chain variants of a landmark rejected)
extends: ours-open-world-arcs
set:
  - "recognizer.params.surplus_max=0.2"
