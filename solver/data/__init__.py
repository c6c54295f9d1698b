"""Measured device data shipped with ddrc (see PROVENANCE.md)."""
