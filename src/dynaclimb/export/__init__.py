"""The robot written for other tools (MuJoCo's MJCF)."""
