"""Reports: operation-count tables and model summaries (Markdown, JSON)."""
from .tables import markdown_table, ops_json, ops_markdown, robot_summary

__all__ = ["markdown_table", "ops_json", "ops_markdown", "robot_summary"]
