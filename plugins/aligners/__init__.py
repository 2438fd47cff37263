"""Venue-map-to-world aligners (paper IV-C): MAGSAC + Levenberg-Marquardt, RANSAC, ICP.

Not implemented yet, so nothing here is registered (see the exploration issue).
"""
