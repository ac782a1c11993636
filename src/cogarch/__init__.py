"""cogarch: integrated cognitive architecture for robot learning of action and language."""

__version__ = "0.1.0"
