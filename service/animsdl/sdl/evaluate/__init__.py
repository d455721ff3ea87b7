"""Evaluation: Hermite parameter curves, NURBS curves, motion paths by arc length, channels with
their warps, time ranges, and the measures a document reports.
"""
