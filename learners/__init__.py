"""Optional RL on top of the environments (Stable-Baselines3, Ray). Built in a later issue."""
