"""Markdown reports (the only layer that draws, through workbench.plotting)."""
from .render import write_report
from .writer import MARKER, ReportExistsError, ReportPathError, staged_directory

__all__ = ["MARKER", "ReportExistsError", "ReportPathError", "staged_directory", "write_report"]
