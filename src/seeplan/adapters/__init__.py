"""Perception adapters: perception's answers in the decision core's terms.

Top-down recognition and recognition plug-ins as shape sources
(:class:`~seeplan.feasibility.oracle.ShapeSource`), and the priors that read a
perceived scene (``extents``).  The decision core (``feasibility``), the
planner and the strategies see no perception; this layer joins them.
"""
