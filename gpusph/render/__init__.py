"""Pictures: off-screen pyvista renders of particles and matplotlib profile plots (no physics here)."""
