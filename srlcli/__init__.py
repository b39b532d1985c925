"""srl: state representation learning with robotic priors for mobile-robot navigation."""

__version__ = "0.1.0"
