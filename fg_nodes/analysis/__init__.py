"""Bag analysis: metrics, tables and figures computed from recorded bags only."""
