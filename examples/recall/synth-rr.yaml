# SynthRR: retrieval against weights-free stylised priors, our stand-in for DiffusionRR.
spotter: {name: ppocr}
generator: {name: synth}
recognizer: {name: retrieval}
