"""Example cdpr plugins: a null-space allocator and a PD controller (see methods.py)."""
