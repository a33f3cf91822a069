"""The engine behind ray_caster.py: what makes the program fast, exact and
robust, beside the assignment's own files at the top of the project.

The assignment's files never import this package; it calls them (cast_ray
is the reference every path here is tested against).
"""
