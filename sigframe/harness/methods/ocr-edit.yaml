description: "Ours with the raw OCR baseline: the spotter's reading against each name by edit distance"
paper: Table II, "OCR", in the exploration loop
set: ["recognizer={name: ocr-edit}"]
