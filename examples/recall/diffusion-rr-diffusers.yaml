# DiffusionRR with a local text-to-image diffusion pipeline (set model_path; a GPU helps).
spotter: {name: ppocr}
generator:
  name: diffusers
  params: {model_path: /path/to/local/pipeline, images_per_name: 4, steps: 20, device: cpu}
recognizer: {name: retrieval}
