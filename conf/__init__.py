"""Hydra config groups of momallm-pipeline, installed as ``momallm_pipeline_conf``."""
