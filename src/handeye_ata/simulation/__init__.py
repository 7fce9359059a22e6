"""The session simulator behind `simulate_bag`: settings (profiles in config/simulation), the target and the
cameras, robot models, the session's timeline and the bag and ground-truth writers.

Adding a profile: a config/simulation/NAME.yaml with a `robot` section is a profile (`--profile NAME`); when it
needs a robot model of its own, a class in robots.py registered in robots.MODELS under its `robot.model` name.
"""
