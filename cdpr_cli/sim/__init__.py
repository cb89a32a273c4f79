"""Closed-loop simulation: plant integrator, SMC + allocator loop, runner, sweeps."""
