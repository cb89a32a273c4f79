"""Sensing: what the controller sees of the plant (:mod:`.registry` names the members,
:mod:`.kernels` holds their compiled kernels and setup)."""
