# Chinese-CLIP baseline (Table II); needs local weights (set model_path).
spotter: {name: ppocr}
recognizer: {name: chinese-clip, params: {model_path: /path/to/local/chinese-clip-vit-b-16}}
