"""Robot model: geometry (wrench matrix, eq. 3-6) and platform dynamics (eq. 2, 7-8)."""
