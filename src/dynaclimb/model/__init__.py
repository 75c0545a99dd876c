"""The physics: kinematics and inertia, contact complementarity, modes, the closed form."""
