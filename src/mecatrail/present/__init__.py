"""Showing results: printed equations (text, LaTeX), plots, the top view, animation, the
paper's figures."""
