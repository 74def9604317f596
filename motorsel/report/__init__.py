"""Reports: plots (matplotlib), HTML (jinja2) and Excel (openpyxl). The only importers of those."""
