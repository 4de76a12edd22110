"""Built-in momallm-pipeline stages (installed as ``momallm_pipeline_plugins``)."""
