"""The config: a YAML file read, checked section by section, and built into a run."""
