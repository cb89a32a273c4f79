"""Scenario files: pydantic models (:mod:`.models`), YAML loader with positions (:mod:`.loader`)."""
