"""Whole studies: config, plan, backends, statistics, tables, figures and the report."""
