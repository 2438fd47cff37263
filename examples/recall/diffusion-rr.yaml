# DiffusionRR as the paper ran it: the authors' real AnyText priors (shared data folder).
# Names without a prior image are skipped (never recognised), e.g. Circle K.
spotter: {name: ppocr}
generator:
  name: folder
  params:
    path: ../shared/data/signage-explore/anytext_priors
    names_csv: ../shared/data/signage-explore/names.csv
    on_missing: skip
recognizer: {name: retrieval}
