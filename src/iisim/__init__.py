"""iisim: simulate and analyse stellar intensity-interferometry observations."""

__version__ = "0.1.0"
