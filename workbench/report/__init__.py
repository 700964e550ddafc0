"""Markdown reports (the only layer that draws, through workbench.plotting)."""
from .render import write_report
from .writer import ReportExistsError, staged_directory

__all__ = ["ReportExistsError", "staged_directory", "write_report"]
