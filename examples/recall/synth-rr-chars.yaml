# Beyond the paper: visual features and the soft bag of characters, averaged.
spotter: {name: ppocr}
generator: {name: synth}
recognizer: {name: retrieval, params: {evidence: visual+chars}}
