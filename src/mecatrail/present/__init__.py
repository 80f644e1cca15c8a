"""Showing results: printed equations (text, LaTeX), plots, the top view, animation, the
paper's figures, and the interactive viewer in the browser (``viewer``, ``scene``)."""
