# CLIP baseline (Table II); needs local weights (set model_path).
spotter: {name: ppocr}
recognizer: {name: clip, params: {model_path: /path/to/local/clip-vit-b-16}}
