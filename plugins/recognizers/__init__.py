"""Recognizers (paper IV-B, Eq. 1; Table II): DiffusionRR, FontRR, CLIP, OCR + edit distance.

Not implemented yet, so nothing here is registered (see the signage-understanding issue).
"""
