"""The harness: everything that runs, scores and shows episodes, and the only reader of ground truth.

- ``run``: ``sigframe run`` (one episode with its outputs, signals handled);
- ``scoring``: :class:`EpisodeScorer`, the truth-based metrics of an episode;
- ``outputs``: the output writer and the progress bar (episode observers);
- ``recording``: Rerun recordings (an episode observer);
- ``explore``: exploration sweeps (Tables III-IV, Figs. 6-7);
- ``recall``: the recognition bench (Table II);
- ``oracle``: the oracle tour and the explored fraction;
- ``methods``: the paper's compared methods as named presets;
- ``viz``: pictures of worlds, frames and episodes.
"""
