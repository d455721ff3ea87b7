"""The checks that need a whole parsed file: actions (curves, knots, tangents) and the scene
(hierarchy, channels, item types, IK, warps). Each reports into a ``DiagnosticSink``.
"""
