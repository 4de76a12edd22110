"""momallm-pipeline: language-grounded interactive object search as pluggable stages.

The core (this package) holds the hook specifications, the data model, the plugin host,
the episode runner, metrics, reports and the CLI; it knows no concrete stage.
"""

__version__ = "0.1.0"
