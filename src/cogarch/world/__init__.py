"""The simulated world: tabletop scene, perception, human partner, environment."""
