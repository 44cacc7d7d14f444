"""Shape sources: analytic curves, polygons, vector drawings and mesh outlines."""
