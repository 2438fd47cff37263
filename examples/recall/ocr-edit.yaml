# The OCR baseline (Table II): the spotter's string against each name, normalised Levenshtein.
spotter: {name: ppocr}
recognizer: {name: ocr-edit}
