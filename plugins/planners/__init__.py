"""Next-best-pose planners (paper IV-C, Eqs. 3-5): signage-aware, RRT exploration, nearest frontier.

Not implemented yet, so nothing here is registered (see the exploration issue).
"""
