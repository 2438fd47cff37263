# FontRR (Table II): retrieval against plain-font priors (Arimo / Noto Sans CJK Regular).
spotter: {name: ppocr}
generator: {name: font}
recognizer: {name: retrieval}
