"""Reports: operation-count tables and model summaries (Markdown, JSON)."""
from .tables import markdown_table, ops_json, ops_markdown, planar_summary, platform_summary, serial_summary

__all__ = ["markdown_table", "ops_json", "ops_markdown", "planar_summary", "platform_summary", "serial_summary"]
