"""The HTTP API (service contract §3)."""
