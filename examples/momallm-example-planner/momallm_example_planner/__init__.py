"""An example third-party stage package for momallm-pipeline."""
