"""lightgrasp: lightweight vision-based grasping for grocery pick-and-pack.

Layers, from math up to the CLI (imports flow upward only):
geometry -> kinematics -> perception -> hardware -> sim -> task -> bench -> data -> cli.
``lightgrasp.errors`` and ``lightgrasp.config`` sit below all of them.
Importing the package does no work and pulls in no optional dependency.
"""

__version__ = "0.1.0"
