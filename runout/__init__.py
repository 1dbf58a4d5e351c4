"""runout: run-out of rock falls and landslides with Vardoulakis' sliding-block model."""

__version__ = "0.1.0"
