"""Switchable physical processes (see riverice.processes.base)."""
