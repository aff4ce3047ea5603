"""Reports of an analysis or fixture: pictures, HTML and CSV."""
