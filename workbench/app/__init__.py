"""The application: study files, the command line, the report and its figures."""
