"""Robot models (URDF + controller TOML), shipped as package data (spel.robots)."""
